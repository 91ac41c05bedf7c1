"""The co-simulation master: waves, hull and tendon FMUs stepped through FMI, coupled at the hinge.

Execution per macro step [t_n, t_n + H] (the waves do not depend on the
bodies' state, so they run one-way, as OpenFAST's glue code runs its wave
module):

1. the wave field's outputs at t_n go to the hull (elevation, strip
   kinematics) and the tendon (node kinematics), as the system
   description (``system.toml``) connects them;
2. the coupling scheme advances hull and tendon together, exchanging the
   hinge force and motion (``orchestrator.engine.coupling``);
3. the bodies' positions go back to the wave field's stations and the wave
   field steps to t_n + H;
4. the observers record and show progress (``orchestrator.engine.run_loop``).

The explicit Jacobi exchange of generic FMI masters is the other system
here: every FMU steps from the outputs at t_n. Both run in the one run loop.
Errors inside an FMU reach the user with the FMU's own log message and the
time; the rows computed so far stay on disk.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from orchestrator.engine.bodies import FmuForceBody, FmuMotionBody
from orchestrator.engine.coupling import (JACOBI, JACOBI_PAIRINGS, ExplicitMotionForce, choose_pairing, choose_scheme,
                                          make_algorithm, scheme_class)
from orchestrator.engine.initialise import explicit_loop_gains, initialise_system, rest_state
from orchestrator.engine.observers import (FaceCrossingObserver, ProgressObserver, TendonShapeObserver,
                                           TimeSeriesObserver)
from orchestrator.engine.outputs import Sample, columns
from orchestrator.engine.run_loop import Interrupted, LoopEnd, RunResult, end_status, run_loop, stop_requests
from orchestrator.engine.slave import FmuError, Slave
from orchestrator.engine.system import InterfaceError, check_interfaces, connect, expand_connections

__all__ = ["CoSimulation", "RunResult", "InterfaceError", "CouplingError", "FmuSystem"]

_HULL_EXTRA = ["hinge_x", "hinge_y", "pitch", "cm_y", "top_wet", "bottom_dry"]
_TENDON_EXTRA = ["probe_y", "setdown"]


EXPLICIT_PAIRING = {ExplicitMotionForce.name: "hull-motion", **{c.name: c.pairing for c in JACOBI_PAIRINGS.values()}}
"""Each explicit scheme's pairing, whose loop gain (``explicit_loop_gains``) says whether it is stable."""


def _refuse_unstable(scheme: str, gains: dict, step: float) -> None:
    gain = gains[EXPLICIT_PAIRING[scheme]]
    if gain <= 1.0:
        return
    other = min(gains, key=gains.get)
    hint = (f"explicit-jacobi-{other} (loop gain {gains[other]:.3g})" if gains[other] < 1.0 else
            "a smaller run.macro_step")
    raise UnstableCouplingError(
        f"run.coupling = {scheme!r}: its loop gain at run.macro_step = {step:g} s is {gain:.3g} (> 1: the explicit "
        f"exchange diverges and the run would end in a blow-up that looks physical); use the default coupling "
        f"(auto) or {hint}, or set run.allow_unstable_coupling = true to run it anyway (docs/coupling.md)")


class UnstableCouplingError(ValueError):
    """An explicit coupling scheme whose loop gain exceeds one for the scenario: it would blow up within a
    few steps and end as a physical-looking stop (a slack tendon); refused before the first step."""


class CouplingError(RuntimeError):
    """The coupling iteration did not converge, even on the smallest step allowed: numerics, not physics."""

    def __init__(self, scheme: str, t: float, h: float, residual: float, tolerance: float, unit: str = ""):
        self.scheme, self.time, self.step, self.residual = scheme, t, h, residual
        super().__init__(f"t = {t:.6g} s: coupling ({scheme}) did not converge on a step of {h:.4g} s: "
                         f"residual {residual:.4g} {unit}above the tolerance {tolerance:.4g} "
                         "(run.coupling_max_halvings reached)")


class FmuSystem:
    """The three FMUs of a run, opened, checked, connected and initialised for one coupling scheme.

    ``scheme`` is resolved here (``auto`` needs the static tension, which the hull FMU gives). After
    construction: ``slaves``, ``sizes``, ``scheme``, ``links`` (system.toml's connections, checked),
    ``local`` (the bodies that evaluate the sea themselves), ``lam0`` (the hinge force at rest).
    """

    def __init__(self, sc, paths: dict, hold: float | None = None):
        self.sc, self.paths = sc, {k: Path(v) for k, v in paths.items()}
        for k, p in self.paths.items():
            if not p.is_file():
                raise FileNotFoundError(f"{k} FMU not found: {p}")
        run = sc["run"]
        self.slaves = {}
        try:
            for name in ("waves", "hull", "tendon"):
                self.slaves[name] = Slave(self.paths[name], name)
            self.sizes = check_interfaces(self.slaves, self.paths)
            tension, lateral_mass, _ = rest_state(self.paths["hull"], sc)
            # the explicit exchange's loop gain of each pairing ({pairing: gain}); None for the others
            self.jacobi_gains = None
            self.auto = run["coupling"] == "auto"
            if run["coupling"] == JACOBI or run["coupling"] in EXPLICIT_PAIRING:
                self.jacobi_gains = explicit_loop_gains(self.paths, sc, tension, float(run["macro_step"]))
                self.scheme = choose_pairing(self.jacobi_gains) if run["coupling"] == JACOBI else run["coupling"]
                if not run["allow_unstable_coupling"]:
                    _refuse_unstable(self.scheme, self.jacobi_gains, float(run["macro_step"]))
            else:
                gains = {}

                def tendon_motion_gain():
                    gains.update(explicit_loop_gains(self.paths, sc, tension, float(run["macro_step"])))
                    return gains["tendon-motion"]

                self.scheme = choose_scheme(run["coupling"], sc["tendon"]["model"], lateral_mass,
                                            sc["tendon"]["length"], tension, float(run["macro_step"]),
                                            tendon_motion_gain)
                if self.scheme in EXPLICIT_PAIRING:
                    self.jacobi_gains = gains
            cls = scheme_class(self.scheme)
            jacobi = getattr(cls, "whole_system", False)
            # with run.wave_evaluation = local (not for the explicit exchange, which is what other
            # tools run) the bodies the waves load evaluate the sea themselves: no connections to them
            local = run["wave_evaluation"] == "local" and not jacobi
            self.local = {"hull": local and run["forcing"] in ("hull", "all"),
                          "tendon": local and run["forcing"] == "all"}
            self.pairs = expand_connections(sc, self.sizes.nodes, self.sizes.strips, cls.pairing if jacobi else None)
            self.links = connect(self.slaves, self.pairs, skip=lambda body: self.local.get(body, False))
            if hold is None:
                hold = float(run["macro_step"]) / 2 if jacobi else 0.0
            self.lam0 = initialise_system(self.slaves, self.paths, sc, self.sizes,
                                          "prescribed" if cls.hull_takes_motion else "free", self.local,
                                          tension, hold, tendon_motion=getattr(cls, "pairing", "") == "tendon-motion")
        except BaseException:
            self.close()
            raise

    def port_link(self, src: str, dst: str):
        """The (source port, destination port) pair of the link src -> dst, or None."""
        link = self.links.get((src, dst))
        if link is None:
            return None
        s, sv, d, dv = link
        return s.port_refs(sv), d.port_refs(dv, write=True)

    def physics_times(self) -> dict:
        """Of each FMU's time, what its physics took [s] (the rest is FMI and adapter overhead)."""
        out = {}
        for name, s in self.slaves.items():
            if s.has("physics_wall_time") and not s._fatal:
                try:
                    out[f"{name}_physics"] = float(s.get(["physics_wall_time"])["physics_wall_time"])
                except FmuError:
                    pass
        return out

    def tendon_shape(self):
        """(heights [m], lateral displacements [m]) of the tendon's nodes, anchor excluded."""
        n = self.sizes.nodes
        x = self.slaves["tendon"].get([f"node[{i}].x" for i in range(1, n + 1)])
        y = self.slaves["tendon"].get([f"node[{i}].y" for i in range(1, n + 1)])
        return ([x[f"node[{i}].x"] for i in range(1, n + 1)], [y[f"node[{i}].y"] for i in range(1, n + 1)])

    def close(self):
        for s in self.slaves.values():
            s.close()


class CoupledSystem:
    """Hull and tendon FMUs under a two-body coupling algorithm, with the waves one-way."""

    def __init__(self, fmus: FmuSystem, timing: dict):
        run = fmus.sc["run"]
        self.fmus, self.timing = fmus, timing
        cls = scheme_class(fmus.scheme)
        self.motion = cls.hull_takes_motion
        self.residual_unit = cls.residual_unit
        hull, tendon = fmus.slaves["hull"], fmus.slaves["tendon"]
        self.hull_body = FmuMotionBody(hull, extra=_HULL_EXTRA) if self.motion else FmuForceBody(hull, _HULL_EXTRA)
        self.tendon_body = FmuForceBody(tendon, extra=_TENDON_EXTRA)
        self.algo = make_algorithm(fmus.scheme, self.hull_body, self.tendon_body, fmus.lam0, **cls.options(run))
        self.max_halvings = int(run["coupling_max_halvings"])
        self.transfers = {k: fmus.port_link(*k) for k in (("waves", "tendon"), ("waves", "hull"),
                                                            ("hull", "waves"), ("tendon", "waves"))}
        # the waves FMU steps when a body takes its outputs, or for the elevation column alone
        self.step_waves = not fmus.local["hull"]
        self.eta_port = hull.port(["sea_eta"]) if fmus.local["hull"] else fmus.slaves["waves"].port(["eta"])
        self.first = (hull.get(_HULL_EXTRA), tendon.get(_TENDON_EXTRA))
        self.face_port = hull.port(["top_wet", "bottom_dry"])
        self.rep = None
        self.diag = {"residual_unit": "", "max_coupling_residual": 0.0, "rms_coupling_residual": 0.0,
                     "max_gap_m": 0.0, "energy_residual_sum_J": 0.0, "energy_residual_abs_sum_J": 0.0,
                     "corrector_iterations": 0, "macro_steps": 0, "retried_steps": 0, "body_retries": 0,
                     "smallest_step_s": float(run["macro_step"]), "wave_evaluation": run["wave_evaluation"],
                     "coupling_scheme": fmus.scheme}
        self._res2 = 0.0
        self._n_acc = 0

    def _transfer(self, src: str, dst: str):
        link = self.transfers[(src, dst)]
        if link:
            link[1].write(link[0].read())

    def step(self, t: float, h: float):
        self.rep = self._advance(t, h, 0)
        self.diag["macro_steps"] += 1

    def _advance(self, t: float, h: float, depth: int):
        """The coupled system from t to t + h [s]: waves to the bodies, one coupling step, the bodies'
        positions back to the waves, the waves to t + h. A coupling step that does not converge left
        both bodies at t; it is retried as two steps of h/2, down to ``max_halvings`` halvings, and
        then the run stops with a :class:`CouplingError` naming the scheme, the time and the residual.
        Returns the report of the last accepted step."""
        clock = time.perf_counter
        diag = self.diag
        c0 = clock()
        self._transfer("waves", "tendon")
        self._transfer("waves", "hull")
        c1 = clock()
        try:
            rep = self.algo.step(t, h)
        except FmuError as exc:
            # a body refused the step (fmi2Discard: its Newton iteration, or a state out of the
            # model's range): retry smaller too; what persists on the smallest step is reported as is
            if depth < self.max_halvings and exc.status == "DISCARD":
                rep = None
                diag["body_retries"] += 1
            else:
                raise
        c2 = clock()
        self.timing["master"] += c1 - c0
        self.timing["coupling"] += c2 - c1
        if rep is None or not rep.converged:
            if depth >= self.max_halvings:
                raise CouplingError(self.fmus.scheme, t, h, rep.residual, rep.tolerance, self.residual_unit + " ")
            diag["retried_steps"] += 1
            diag["smallest_step_s"] = min(diag["smallest_step_s"], h / 2)
            self._advance(t, h / 2, depth + 1)
            return self._advance(t + h / 2, h / 2, depth + 1)
        self._transfer("hull", "waves")
        self._transfer("tendon", "waves")
        if self.step_waves:
            self.fmus.slaves["waves"].do_step(t, h)
        self.timing["waves"] += clock() - c2
        diag["max_coupling_residual"] = max(diag["max_coupling_residual"], rep.residual)
        diag["max_gap_m"] = max(diag["max_gap_m"], float(np.max(np.abs(rep.gap))))
        diag["energy_residual_sum_J"] += rep.energy_residual
        diag["energy_residual_abs_sum_J"] += abs(rep.energy_residual)
        diag["corrector_iterations"] += rep.iterations
        self._res2 += rep.residual**2
        self._n_acc += 1
        return rep

    def sample(self) -> Sample:
        rep = self.rep
        if rep is None:
            hx, tx = self.first
            lam = self.fmus.lam0
            return Sample(hx["hinge_x"], hx["hinge_y"], hx["pitch"], hx["cm_y"], lam[0], lam[1], 0.0,
                          tx["probe_y"], tx["setdown"], top_wet=hx["top_wet"], bottom_dry=hx["bottom_dry"])
        hx = self.hull_body.read_extra()
        tx = self.tendon_body.read_extra()
        return Sample(hx["hinge_x"], hx["hinge_y"], hx["pitch"], hx["cm_y"], rep.force[0], rep.force[1],
                      self.eta_port.read()[0], tx["probe_y"], tx["setdown"],
                      joint_residual=0.0 if self.motion else rep.residual,
                      force_residual=rep.residual if self.motion else 0.0, energy_residual=rep.energy_residual,
                      top_wet=hx["top_wet"], bottom_dry=hx["bottom_dry"])

    def faces(self):
        """(top wet, bottom dry) of the hull now, as booleans."""
        return tuple(v > 0.5 for v in self.face_port.read())

    def shape(self):
        return self.fmus.tendon_shape()

    def finish(self):
        """The diagnostics, and the time books split by FMU (what the coupling loop spent outside the
        two FMUs is the master's)."""
        diag = self.diag
        diag["residual_unit"] = ("N (force residual |R - lam|)" if self.motion else "m/s (joint residual |g|)")
        diag["rms_coupling_residual"] = math.sqrt(self._res2 / max(self._n_acc, 1))
        self.timing["hull"] = self.hull_body.time
        self.timing["tendon"] = self.tendon_body.time
        self.timing["master"] += self.timing.pop("coupling") - self.hull_body.time - self.tendon_body.time


class JacobiSystem:
    """Every FMU steps from the outputs at t_n: the explicit exchange of generic FMI masters."""

    def __init__(self, fmus: FmuSystem, timing: dict):
        self.fmus, self.timing = fmus, timing
        s = fmus.slaves
        self.exchange = scheme_class(fmus.scheme)(fmus.links, [(n, s[n]) for n in ("waves", "hull", "tendon")],
                                                  timing)
        self.hull_out = s["hull"].vrs(["hinge_x", "hinge_y", "pitch", "cm_y", "reaction_fx", "reaction_fy", "top_wet",
                                       "bottom_dry"])
        self.ten_out = s["tendon"].vrs(["probe_y", "setdown"])
        self.eta_vr = s["waves"].vrs(["eta"])
        self.diag = {"coupling_scheme": fmus.scheme, "macro_steps": 0, "wave_evaluation": "fmu"}
        if fmus.jacobi_gains is not None:
            self.diag["explicit_loop_gains"] = dict(fmus.jacobi_gains)

    def step(self, t: float, h: float):
        self.exchange.step(t, h)
        self.diag["macro_steps"] += 1

    def sample(self) -> Sample:
        s = self.fmus.slaves
        hx, hy, ph, cy, fx, fy, top, bottom = s["hull"].get_real(self.hull_out)
        py, sd = s["tendon"].get_real(self.ten_out)
        return Sample(hx, hy, ph, cy, fx, fy, s["waves"].get_real(self.eta_vr)[0], py, sd, top_wet=top,
                      bottom_dry=bottom)

    def faces(self):
        """(top wet, bottom dry) of the hull now, as booleans."""
        return tuple(v > 0.5 for v in self.fmus.slaves["hull"].get_real(self.hull_out[-2:]))

    def shape(self):
        return self.fmus.tendon_shape()

    def finish(self):
        self.timing.pop("coupling", None)


class CoSimulation:
    """One co-simulation run of a scenario with the FMUs at ``fmu_paths`` ({waves, hull, tendon}).

    ``run()`` writes ``timeseries.csv`` (and ``tendon_shape.csv`` with ``run.shape_interval``) into
    ``out_dir`` when one is given, and returns a :class:`RunResult`; ``run.json`` is the
    application's to write (``orchestrator.app.results``).
    """

    def __init__(self, scenario, fmu_paths: dict, out_dir=None, progress: bool = True, label: str | None = None):
        self.sc = scenario
        self.paths = {k: Path(v) for k, v in fmu_paths.items()}
        for k, p in self.paths.items():
            if not p.is_file():
                raise FileNotFoundError(f"{k} FMU not found: {p}")
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.progress_enabled = progress
        self.label = label or f"{scenario.name} {scenario['tendon']['model']}"

    def _observers(self, system, H: float) -> list:
        run, tendon = self.sc["run"], self.sc["tendon"]
        obs = [ProgressObserver(self.label, int(round(run["duration"] / H)) * H, self.progress_enabled),
               self.faces]
        if self.out_dir is None:
            return obs
        self.out_dir.mkdir(parents=True, exist_ok=True)
        cols = columns(tendon["probe_height"])
        obs.insert(0, TimeSeriesObserver(self.out_dir / "timeseries.csv", cols,
                                         int(round(run["output_interval"] / H)), tendon["length"]))
        interval = float(run["shape_interval"])
        if interval:
            obs.insert(1, TendonShapeObserver(self.out_dir / "tendon_shape.csv", int(round(interval / H))))
        return obs

    def run(self) -> RunResult:
        run = self.sc["run"]
        H = float(run["macro_step"])
        n_steps = int(round(run["duration"] / H))
        t_wall0 = time.perf_counter()
        timing = {"waves": 0.0, "hull": 0.0, "tendon": 0.0, "coupling": 0.0, "master": 0.0}
        extra = {"solver": "cosimulation", "fmus": {k: str(v) for k, v in self.paths.items()}}
        cols = columns(self.sc["tendon"]["probe_height"])
        with stop_requests() as stop:
            try:
                fmus = FmuSystem(self.sc, self.paths)
            except UnstableCouplingError as exc:
                # refused before the first step: a fault of the setup, nothing to keep
                return RunResult("failed", self.out_dir, 0.0, time.perf_counter() - t_wall0, str(exc), {}, {}, cols,
                                 {**extra, "setup_failed": True})
            except FmuError as exc:
                if stop.signum is not None:  # a Ctrl-C inside an FMU's initialisation fails that call
                    exc = Interrupted(stop.signum)
                status, message = end_status(LoopEnd(0.0, exc))
                # the FMUs would not load or initialise: no step was taken, nothing to keep
                return RunResult(status, self.out_dir, 0.0, time.perf_counter() - t_wall0, message, {}, {}, cols,
                                 {**extra, "setup_failed": True})
            system, end, diag = None, LoopEnd(0.0, None), {}
            self.faces = FaceCrossingObserver()
            try:
                whole = getattr(scheme_class(fmus.scheme), "whole_system", False)
                system = (JacobiSystem if whole else CoupledSystem)(fmus, timing)
                diag = system.diag
                t0 = time.perf_counter()
                end = run_loop(system, n_steps, H, self._observers(system, H), stop_on=(FmuError, CouplingError))
                if isinstance(end.error, FmuError) and stop.signum is not None:
                    end = LoopEnd(end.time, Interrupted(stop.signum))
                # what the loop spent outside the FMUs' own calls is the master's
                timing["master"] = (time.perf_counter() - t0) - sum(v for k, v in timing.items() if k != "master")
            finally:
                if system is not None:
                    system.finish()
                timing.update(fmus.physics_times())
                fmus.close()
        status, message = end_status(end)
        if status == "failed" and fmus.scheme in EXPLICIT_PAIRING:
            gain = fmus.jacobi_gains[EXPLICIT_PAIRING[fmus.scheme]]
            other = ("run.coupling = ijcsa, whose steps converge," if fmus.auto else "the default coupling (auto)")
            message += (f"\n  note: run.coupling = {fmus.scheme}{' (chosen by auto)' if fmus.auto else ''} is an "
                        f"explicit exchange (loop gain {gain:.3g} at this step, by the one-step estimate of "
                        f"docs/coupling.md): a stop like this one may be its numerical divergence rather than "
                        f"physics; {other} tells them apart")
        extra["face_crossings"] = self.faces.record()
        return RunResult(status, self.out_dir, end.time, time.perf_counter() - t_wall0, message, diag, timing,
                         cols, extra)
