"""Initialisation of the coupled system at its static equilibrium, through FMI only.

The order is that of the physics: the hull's static equilibrium about the
tendon top gives the top tension; the tendon takes its static shape under
that tension; the hull sits on the tendon's top at its pitch equilibrium
there; the wave field gets its stations where the bodies are. Every value
set goes through ``Slave.initialize`` and is recorded there (``applied``),
which is what the SSP export writes for other tools.
"""
from __future__ import annotations

import numpy as np

from fmus.common.hinge import COMPLIANCE, COMPLIANCE_POSITION, COMPLIANCE_VELOCITY, HINGE_MODES, IMPEDANCE

from orchestrator.engine.slave import Slave
from orchestrator.engine.system import SystemSizes

__all__ = ["static_state", "static_tension", "rest_state", "initialise_system", "explicit_loop_gains",
           "hull_fmu_parameters"]


def hull_fmu_parameters(sc, hinge_mode: str = "prescribed") -> dict:
    """The hull FMU's parameters of ``sc``, in ``hinge_mode`` (by name; the FMU takes its code)."""
    hp = sc.hull_parameters()
    for k in ("stop_on_submergence",):
        hp[k] = bool(hp[k])
    return {**hp, "hinge_mode": HINGE_MODES.index(hinge_mode)}


def static_state(hull_fmu, sc, height: float) -> tuple[float, float]:
    """(the top tension [N], the lateral mass at the hinge [kg]) of the hull held at rest on a hinge
    at ``height`` [m]: a probe instance of the hull FMU in ``hinge_mode = fixed`` at its stable pitch
    equilibrium."""
    probe = Slave(hull_fmu, "hull_equilibrium")
    try:
        probe.initialize(0.0, {**hull_fmu_parameters(sc, "fixed"), "initial_hinge_height": height})
        out = probe.get(["tension_demand", "lateral_mass"])
        return out["tension_demand"], out["lateral_mass"]
    finally:
        probe.close()


def rest_state(hull_fmu, sc) -> tuple[float, float, float]:
    """(top tension [N], lateral mass [kg], hinge height [m]) of the system at rest. The inextensible
    tendons hold the hinge at ``tendon.length``; the spring with ``EA > 0`` stretches under the tension
    it carries, its ``tendon.length`` being the unstretched one: the hinge sits where the chord
    l (1 + T / EA) and the hull's tension T at that height agree (a fixed point, by secant steps on
    the hull FMU's static probe; the map contracts: dT/dX l / EA is 0.2 for Case 1 at EA = 4e9 N)."""
    t = sc["tendon"]
    l, EA = float(t["length"]), float(t["EA"]) if t["model"] == "spring" else 0.0
    T, m = static_state(hull_fmu, sc, l)
    if EA <= 0.0:
        return T, m, l
    x0, g0 = l, l * (1 + T / EA) - l
    x1 = l * (1 + T / EA)
    for _ in range(30):
        T, m = static_state(hull_fmu, sc, x1)
        g1 = l * (1 + T / EA) - x1
        if abs(g1) <= 1e-12 * l:
            return T, m, x1
        x0, x1, g0 = x1, x1 - g1 * (x1 - x0) / (g1 - g0), g1
    raise ValueError(f"no rest state of the spring (tendon.EA = {EA:g} N) found in 30 secant steps: chord "
                     f"{x1:.6g} m against {l * (1 + T / EA):.6g} m")


def static_tension(hull_fmu, sc, height: float) -> float:
    """The top tension [N] of :func:`static_state`."""
    return static_state(hull_fmu, sc, height)[0]


def explicit_loop_gains(paths: dict, sc, tension: float, step: float) -> dict:
    """The loop gain [-] of each pairing of the explicit exchange at step ``step`` [s] (docs/coupling.md,
    "The loop gain of an explicit exchange"), from one still-water step of probe instances at rest:

    - ``hull-motion`` (the hull follows the tendon, the tendon takes the hull's force): the spectral
      radius of the hull's step impedance (2 x 4, d step-average force / d end state, prescribed
      hinge: ``dfx_dx`` ...) times the tendon top's step compliance (4 x 2, d end state / d force:
      ``dx_dfx`` ...). A heavy hull's impedance is its inertia, in the end velocity's columns;
    - ``tendon-motion`` (the tendon's top follows the hull, the hull takes the tendon's force): the
      hull's lateral step compliance with its hinge free (``dy_dfy``) over the tendon top's (the
      inverse of the latter is the motion-driven tendon's impedance).

    An explicit exchange is stable where its gain is below one."""
    extra = {"hold_inputs_until": 0.0}
    hp = hull_fmu_parameters(sc)
    with Slave(paths["tendon"], "tendon_gain") as t:
        t.initialize(0.0, {**sc.tendon_parameters(), **extra}, inputs={"hinge_fx": tension, "hinge_fy": 0.0})
        top = t.get(["hinge_x", "hinge_y", "hinge_vx", "hinge_vy"])
        t.do_step(0.0, step)
        c = t.get(list(COMPLIANCE))
        # rows (x, y, vx, vy) of the end state, columns (fx, fy)
        C = np.array([[c[n] for n, i, j, _ in COMPLIANCE_POSITION if i == r] for r in range(2)]
                     + [[c[n] for n, i, j, _ in COMPLIANCE_VELOCITY if i == r] for r in range(2)])
        c_tendon = abs(c["dy_dfy"])
    with Slave(paths["hull"], "hull_gain") as h:
        h.initialize(0.0, {**hp, **extra, "initial_hinge_height": top["hinge_x"]},
                     inputs={"hinge_x_end": top["hinge_x"], "hinge_y_end": top["hinge_y"],
                             "hinge_vx_end": 0.0, "hinge_vy_end": 0.0})
        h.do_step(0.0, step)
        z = h.get([n for n, *_ in IMPEDANCE])
        Z = np.zeros((2, 4))
        for n, i, j, _ in IMPEDANCE:
            Z[i, j] = z[n]
    with Slave(paths["hull"], "hull_gain_free") as h:
        h.initialize(0.0, {**hp, **extra, "initial_hinge_height": top["hinge_x"],
                           "hinge_mode": HINGE_MODES.index("free")},
                     inputs={"hinge_fx": tension, "hinge_fy": 0.0})
        h.do_step(0.0, step)
        c_hull = abs(h.get(["dy_dfy"])["dy_dfy"])
    return {"hull-motion": float(np.max(np.abs(np.linalg.eigvals(Z @ C)))),
            "tendon-motion": c_hull / max(c_tendon, 1e-300)}


def initialise_system(slaves: dict, paths: dict, sc, sizes: SystemSizes, hull_mode: str, local: dict,
                      tension: float, hold: float = 0.0, tendon_motion: bool = False) -> np.ndarray:
    """Initialise the waves, hull and tendon FMUs of ``slaves``; return the hinge force at rest
    (on the tendon top, [N]). ``tension``: :func:`static_state`'s at the tendon's length. ``local``:
    {body: evaluates the sea itself}. ``hold`` > 0 sets every FMU's ``hold_inputs_until``: steps
    before it use the inputs set here (the explicit Jacobi exchange, as exported to SSP, starts so).
    ``tendon_motion``: the explicit exchange's pairing in which the tendon's top follows the hull's
    surge and the hull takes the tendon's lateral force (``hull_mode`` is then ignored)."""
    run = sc["run"]
    extra = {"hold_inputs_until": hold} if hold else {}
    # the tendon-motion pairing: every FMU takes its partners' values of t_n and carries them across
    hull_pairing = {"lateral_force_input": True, "extrapolate_inputs": True} if tendon_motion else {}
    tendon_pairing = {"top_motion_input": True, "extrapolate_inputs": True} if tendon_motion else {}
    if tendon_motion:
        hull_mode = "prescribed"
    sea = sc.waves_fmu_parameters("waves_")
    sea_hull = {"local_waves": True, **sea} if local["hull"] else {}
    sea_tendon = {"local_waves": True, "waves_displaced": bool(run["displaced_kinematics"]), **sea} \
        if local["tendon"] else {}
    hp = hull_fmu_parameters(sc, hull_mode)
    hull, tendon, waves = slaves["hull"], slaves["tendon"], slaves["waves"]
    T0 = tension
    # with an initial offset the top sits lower (the setdown), so the tension is taken again there: the
    # fixed point an importer's initialisation-mode exchange converges to (libcosim's does)
    if run["initial_offset"]:
        t_probe = Slave(paths["tendon"], "tendon_shape")
        try:
            t_probe.initialize(0.0, {**sc.tendon_parameters(), "initial_top_offset": run["initial_offset"]},
                               inputs={"hinge_fx": T0, "hinge_fy": 0.0})
            T0 = static_tension(paths["hull"], sc, t_probe.get(["hinge_x"])["hinge_x"])
        finally:
            t_probe.close()
    # the tendon in its static shape under that tension (with the initial offset)
    tendon.initialize(0.0, {**sc.tendon_parameters(), "initial_top_offset": run["initial_offset"], **extra,
                            **sea_tendon, **tendon_pairing},
                      inputs={"hinge_fx": T0, "hinge_fy": 0.0})
    top = tendon.get(["hinge_x", "hinge_y", "hinge_vx", "hinge_vy", "reaction_fy"])
    # the hull on the tendon's top, at its pitch equilibrium there
    hull.initialize(0.0, {**hp, "initial_hinge_height": top["hinge_x"], "initial_surge": top["hinge_y"],
                          **extra, **sea_hull, **hull_pairing},
                    inputs={"hinge_fx": T0, "hinge_x_end": top["hinge_x"], "hinge_y_end": top["hinge_y"],
                            "hinge_vx_end": top["hinge_vx"], "hinge_vy_end": top["hinge_vy"],
                            **({"hinge_fy": top["reaction_fy"]} if tendon_motion else {})})
    T0 = hull.get(["tension_demand"])["tension_demand"]
    # the wave field, with the stations where the bodies are
    NT, NH = sizes.nodes, sizes.strips
    station = {}
    nx = tendon.get([f"node[{i}].x" for i in range(1, NT + 1)])
    for i in range(1, NT + 1):
        station[f"station[{i}].x"] = nx[f"node[{i}].x"]
        station[f"station[{i}].y"] = 0.0
    hs = hull.get([f"strip[{k}].{f}" for k in range(1, NH + 1) for f in ("x", "y")])
    for k in range(1, NH + 1):
        station[f"station[{NT + k}].x"] = hs[f"strip[{k}].x"]
        station[f"station[{NT + k}].y"] = hs[f"strip[{k}].y"]
    waves.initialize(0.0, {**sc.waves_fmu_parameters(), **extra,
                           **({"extrapolate_inputs": True} if tendon_motion else {})}, inputs=station)
    # the tendon's pull at rest: with an initial offset it holds the top back (its static lateral force)
    return np.array([T0, top["reaction_fy"]])
