"""The co-simulation master: waves, hull and tendon FMUs stepped through FMI, coupled at the hinge.

Execution per macro step [t_n, t_n + H] (the waves do not depend on the
bodies' state, so they run one-way, as OpenFAST's glue code runs its wave
module):

1. the wave field's outputs at t_n go to the hull (elevation, strip
   kinematics) and the tendon (node kinematics), as the system
   description (``system.toml``) connects them;
2. the coupling algorithm advances hull and tendon together, exchanging
   the hinge force and motion (``orchestrator.engine.coupling``);
3. the bodies' positions go back to the wave field's stations and the wave
   field steps to t_n + H;
4. observers record and show progress.

Time is t0 + n H, never accumulated. Errors inside an FMU reach the user
with the FMU's own log message and the time; the rows computed so far stay
on disk.
"""
from __future__ import annotations

import json
import math
import platform
import time
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from orchestrator.engine.bodies import FmuForceBody, FmuMotionBody
from orchestrator.engine.coupling import ALGORITHMS, JACOBI, MotionForceNewton, make_algorithm
from orchestrator.engine.observers import CsvRecorder, Progress
from orchestrator.app.scenario import resolve_coupling
from orchestrator.engine.slave import FmuError, Slave

__all__ = ["CoSimulation", "RunResult", "InterfaceError", "CouplingError", "COLUMNS", "write_run_json"]

COLUMNS = ["time_s", "hull_surge_m", "hull_heave_m", "hull_pitch_rad", "top_tension_N", "eta_m",
           "tendon_surge_282m_m", "hinge_fy_N", "hull_cm_surge_m", "setdown_m", "joint_residual_m_s",
           "force_residual_N", "energy_residual_J"]


class InterfaceError(ValueError):
    """FMUs that do not fit together (sizes, names, units, causalities)."""


class CouplingError(RuntimeError):
    """The coupling iteration did not converge, even on the smallest step allowed: numerics, not physics."""

    def __init__(self, scheme: str, t: float, h: float, residual: float, tolerance: float, unit: str = ""):
        self.scheme, self.time, self.step, self.residual = scheme, t, h, residual
        super().__init__(f"t = {t:.6g} s: coupling ({scheme}) did not converge on a step of {h:.4g} s: "
                         f"residual {residual:.4g} {unit}above the tolerance {tolerance:.4g} "
                         "(run.coupling_max_halvings reached)")


@dataclass
class RunResult:
    status: str
    out_dir: Path | None
    end_time: float
    wall_time: float
    message: str = ""
    diagnostics: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)


def _count(slave: Slave, prefix: str, field_: str) -> int:
    n = 0
    while slave.has(f"{prefix}[{n + 1}].{field_}"):
        n += 1
    return n


def load_system_description() -> dict:
    return tomllib.loads(resources.files("orchestrator.engine").joinpath("system.toml").read_text())


def versions() -> dict:
    import fmpy
    import pythonfmu
    import scipy
    from importlib.metadata import PackageNotFoundError, version
    try:
        own = version("tlp-cosim")
    except PackageNotFoundError:
        own = "unknown"
    return {"tlp-cosim": own, "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "fmpy": fmpy.__version__, "pythonfmu": pythonfmu.__version__,
            "platform": platform.platform()}


def write_run_json(path: Path, scenario, result: RunResult, extra: dict | None = None):
    doc = {"status": result.status, "message": result.message, "end_time_s": result.end_time,
           "wall_time_s": result.wall_time, "scenario": scenario.data, "origin": scenario.origin,
           "seed": scenario["waves"]["seed"], "versions": versions(), "diagnostics": result.diagnostics,
           "timing_s": result.timing, "columns": COLUMNS}
    if extra:
        doc.update(extra)
    path.write_text(json.dumps(doc, indent=2, default=float))


def expand_connections(sc, n_nodes: int, n_strips: int, jacobi: bool = False) -> list[tuple[str, str]]:
    """The connections of ``system.toml`` for scenario ``sc``, expanded over their index ranges, as
    ("fmu.variable", "fmu.variable") pairs; with ``jacobi`` also the hinge pair (the explicit
    fixed-step exchange of generic FMI masters)."""
    run = sc["run"]
    flags = {"forcing_all": run["forcing"] == "all", "forcing_hull": run["forcing"] in ("hull", "all"),
             "displaced_kinematics": bool(run["displaced_kinematics"]), "jacobi": jacobi}
    ranges = {"tendon_nodes": n_nodes, "hull_strips": n_strips}
    out = []
    for c in load_system_description()["connection"]:
        if "when" in c and not flags[c["when"]]:
            continue
        idx = range(1, ranges[c["range"]] + 1) if "range" in c else [None]
        for i in idx:
            for f in c.get("fields", [None]):
                kw = {"f": f, "i": i, "j": (i + n_nodes) if i is not None else None}
                out.append((c["from"].format(**kw), c["to"].format(**kw)))
    return out


class TendonShapeRecorder:
    """Streams snapshots of the tendon's node positions, read through FMI, to a long-format CSV."""

    def __init__(self, path, tendon, n_nodes: int):
        self.rec = CsvRecorder(path, ["time_s", "node", "height_m", "lateral_m"])
        self.tendon = tendon
        self.names_x = [f"node[{i}].x" for i in range(1, n_nodes + 1)]
        self.names_y = [f"node[{i}].y" for i in range(1, n_nodes + 1)]

    def snapshot(self, t: float):
        x = self.tendon.get(self.names_x)
        y = self.tendon.get(self.names_y)
        for i, (nx, ny) in enumerate(zip(self.names_x, self.names_y), start=1):
            self.rec.write({"time_s": t, "node": i, "height_m": x[nx], "lateral_m": y[ny]})

    def close(self):
        self.rec.close()


class CoSimulation:
    """One co-simulation run of a scenario with the FMUs at ``fmu_paths`` ({waves, hull, tendon})."""

    def __init__(self, scenario, fmu_paths: dict, out_dir=None, progress: bool = True, label: str | None = None):
        self.sc = scenario
        self.paths = {k: Path(v) for k, v in fmu_paths.items()}
        for k, p in self.paths.items():
            if not p.is_file():
                raise FileNotFoundError(f"{k} FMU not found: {p}")
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.progress_enabled = progress
        self.label = label or f"{scenario.name} {scenario['tendon']['model']}"
        self.timing = {"waves": 0.0, "hull": 0.0, "tendon": 0.0, "coupling": 0.0, "master": 0.0}

    # ------------------------------------------------------------------ set-up
    def _open(self):
        self.waves = Slave(self.paths["waves"], "waves")
        self.hull = Slave(self.paths["hull"], "hull")
        self.tendon = Slave(self.paths["tendon"], "tendon")
        self.slaves = {"waves": self.waves, "hull": self.hull, "tendon": self.tendon}

    def _check_interfaces(self):
        NT = _count(self.tendon, "node", "u")
        NH = _count(self.hull, "strip", "u")
        NS = _count(self.waves, "station", "x")
        if NT == 0 or NH == 0 or NS == 0:
            raise InterfaceError(f"FMUs do not fit: tendon has {NT} nodes, hull {NH} strips, waves {NS} stations "
                                 f"(is each FMU the right kind? {self.paths})")
        if NS != NT + NH:
            raise InterfaceError(f"FMUs do not fit: the waves FMU has {NS} stations but the tendon's {NT} nodes "
                                 f"and the hull's {NH} strips need {NT + NH}; rebuild them together with "
                                 f"'tlp-cosim build --tendon-nodes {NT} --hull-strips {NH}'")
        for name in ("tendon", "hull"):
            s = self.slaves[name]
            for v in ["hinge_fx", "hinge_fy", "hinge_x", "hinge_y", "hinge_vx", "hinge_vy", "dy_dfy", "dvy_dfy"]:
                if not s.has(v):
                    raise InterfaceError(f"FMUs do not fit: the {name} FMU ({s.path.name}) has no variable {v!r}")
        self.NT, self.NH = NT, NH

    def _connections(self, jacobi: bool = False):
        """The connections of the run, checked; with ``run.wave_evaluation = local`` (not for the
        explicit exchange, which is what other tools run) the bodies that the waves load evaluate
        the sea themselves, and their connections with the waves FMU are left out."""
        run = self.sc["run"]
        local = run["wave_evaluation"] == "local" and not jacobi
        self.local = {"hull": local and run["forcing"] in ("hull", "all"), "tendon": local and run["forcing"] == "all"}
        # the waves FMU steps when a body takes its outputs, or for the elevation column alone
        self.step_waves = not self.local["hull"]
        groups: dict[tuple, tuple[list, list]] = {}
        for src, dst in expand_connections(self.sc, self.NT, self.NH, jacobi):
            sf, sv = src.split(".", 1)
            df, dv = dst.split(".", 1)
            if "waves" in (sf, df) and self.local.get(df if sf == "waves" else sf, False):
                continue
            ss, ds = self.slaves[sf], self.slaves[df]
            for s, v, want in ((ss, sv, "output"), (ds, dv, "input")):
                if not s.has(v):
                    raise InterfaceError(f"FMUs do not fit: {s.name} FMU ({s.path.name}) has no variable {v!r}")
                if s.variables[v].causality != want:
                    raise InterfaceError(f"FMUs do not fit: {s.name}.{v} is {s.variables[v].causality}, "
                                         f"a connection needs an {want}")
            us, ud = ss.variables[sv].unit, ds.variables[dv].unit
            if us != ud:
                raise InterfaceError(f"FMUs do not fit: {src} is in {us!r} but {dst} in {ud!r}")
            g = groups.setdefault((sf, df), ([], []))
            g[0].append(ss.variables[sv].valueReference)
            g[1].append(ds.variables[dv].valueReference)
        self.links = {k: (self.slaves[k[0]], v[0], self.slaves[k[1]], v[1]) for k, v in groups.items()}
        # the same links as ports with their buffers, for the inner loop
        self.ports = {k: (self.slaves[k[0]].port_refs(v[0]), self.slaves[k[1]].port_refs(v[1], write=True))
                      for k, v in groups.items()}

    def _transfer(self, src: str, dst: str):
        link = self.ports.get((src, dst))
        if link:
            link[1].write(link[0].read())

    def _initialize(self, hold: float = 0.0):
        """Initialise the FMUs in turn. ``hold`` > 0 sets every FMU's ``hold_inputs_until``: steps before
        it use the inputs set here (the explicit Jacobi exchange, as exported to SSP, starts so)."""
        sc, run = self.sc, self.sc["run"]
        extra = {"hold_inputs_until": hold} if hold else {}
        local = getattr(self, "local", {"hull": False, "tendon": False})
        sea = {"waves_" + k: v for k, v in sc.waves_parameters().items()}
        sea_hull = {"local_waves": True, **sea} if local["hull"] else {}
        sea_tendon = {"local_waves": True, "waves_displaced": bool(run["displaced_kinematics"]), **sea} \
            if local["tendon"] else {}
        hp = sc.hull_parameters()
        hp["inertia_volume_scaling"] = bool(hp["inertia_volume_scaling"])
        tl = sc["tendon"]["length"]
        # 1. the hull's static equilibrium about the tendon top gives the top tension; with an initial
        # offset the top sits lower (the setdown), so the tension is taken again there: the fixed point
        # an importer's initialisation-mode exchange converges to (libcosim's does)
        def tension_at(height):
            probe = Slave(self.paths["hull"], "hull_equilibrium")
            try:
                probe.initialize(0.0, {**hp, "initial_hinge_height": height, "hinge_mode": "fixed"})
                return probe.get(["tension_demand"])["tension_demand"]
            finally:
                probe.close()

        T0 = tension_at(tl)
        if run["initial_offset"]:
            t_probe = Slave(self.paths["tendon"], "tendon_shape")
            try:
                t_probe.initialize(0.0, {**sc.tendon_parameters(), "initial_top_offset": run["initial_offset"]},
                                   inputs={"hinge_fx": T0, "hinge_fy": 0.0})
                T0 = tension_at(t_probe.get(["hinge_x"])["hinge_x"])
            finally:
                t_probe.close()
        # 2. the tendon in its static shape under that tension (with the initial offset)
        self.tendon.initialize(0.0, {**sc.tendon_parameters(), "initial_top_offset": run["initial_offset"], **extra,
                                     **sea_tendon},
                               inputs={"hinge_fx": T0, "hinge_fy": 0.0})
        top = self.tendon.get(["hinge_x", "hinge_y", "hinge_vx", "hinge_vy"])
        # 3. the hull on the tendon's top, at its pitch equilibrium there
        self.hull.initialize(0.0, {**hp, "initial_hinge_height": top["hinge_x"], "initial_surge": top["hinge_y"],
                                   "hinge_mode": self.hull_mode, **extra, **sea_hull},
                             inputs={"hinge_fx": T0, "hinge_x_end": top["hinge_x"], "hinge_y_end": top["hinge_y"],
                                     "hinge_vx_end": top["hinge_vx"], "hinge_vy_end": top["hinge_vy"]})
        T0 = self.hull.get(["tension_demand"])["tension_demand"]
        # 4. the wave field, with the stations where the bodies are
        station = {}
        nx = self.tendon.get([f"node[{i}].x" for i in range(1, self.NT + 1)])
        for i in range(1, self.NT + 1):
            station[f"station[{i}].x"] = nx[f"node[{i}].x"]
            station[f"station[{i}].y"] = 0.0
        hs = self.hull.get([f"strip[{k}].{f}" for k in range(1, self.NH + 1) for f in ("x", "y")])
        for k in range(1, self.NH + 1):
            station[f"station[{self.NT + k}].x"] = hs[f"strip[{k}].x"]
            station[f"station[{self.NT + k}].y"] = hs[f"strip[{k}].y"]
        self.waves.initialize(0.0, {**sc.waves_parameters(), **extra}, inputs=station)
        return np.array([T0, 0.0])

    def _jacobi_steps(self, n_steps, H, every, recorder, diag):
        """The explicit fixed-step exchange of generic FMI masters (libcosim's fixed-step algorithm,
        fmpy's SSP runner): every input takes the connected output at t_n, then every FMU steps.
        The hull follows, over [t_n, t_n + H], the hinge state the tendon had at t_n. Yields t_n+1."""
        tl = self.sc["tendon"]["length"]
        hull_out = self.hull.vrs(["hinge_x", "hinge_y", "pitch", "cm_y", "reaction_fx", "reaction_fy"])
        ten_out = self.tendon.vrs(["probe_y", "setdown"])
        eta_vr = self.waves.vrs(["eta"])
        progress = Progress(self.label, n_steps * H, enabled=self.progress_enabled)
        clock = time.perf_counter

        def row(t):
            hx, hy, ph, cy, fx, fy = self.hull.get_real(hull_out)
            py, sd = self.tendon.get_real(ten_out)
            return {"time_s": t, "hull_surge_m": hy, "hull_heave_m": hx - tl, "hull_pitch_rad": ph,
                    "top_tension_N": fx, "eta_m": self.waves.get_real(eta_vr)[0], "tendon_surge_282m_m": py,
                    "hinge_fy_N": fy, "hull_cm_surge_m": cy, "setdown_m": sd, "joint_residual_m_s": 0.0,
                    "force_residual_N": 0.0, "energy_residual_J": 0.0}

        if recorder:
            recorder.write(row(0.0))
        for n in range(n_steps):
            t = n * H
            c0 = clock()
            # every input from the outputs at t_n, before anything steps
            values = {k: s.get_real(sv) for k, (s, sv, d, dv) in self.links.items()}
            for k, (s, sv, d, dv) in self.links.items():
                d.set_real(dv, values[k])
            c1 = clock()
            self.waves.do_step(t, H)
            c2 = clock()
            self.hull.do_step(t, H)
            c3 = clock()
            self.tendon.do_step(t, H)
            c4 = clock()
            self.timing["master"] += c1 - c0
            self.timing["waves"] += c2 - c1
            self.timing["hull"] += c3 - c2
            self.timing["tendon"] += c4 - c3
            t1 = (n + 1) * H
            if recorder and (n + 1) % every == 0:
                recorder.write(row(t1))
            diag["macro_steps"] = n + 1
            progress.update(t1)
            yield t1
        progress.done()

    def _advance(self, algo, t: float, h: float, depth: int, diag: dict, max_halvings: int, scheme: str):
        """The coupled system from t to t + h [s]: waves to the bodies, one coupling step, the bodies'
        positions back to the waves, the waves to t + h. A coupling step that does not converge left
        both bodies at t; it is retried as two steps of h/2, down to ``max_halvings`` halvings, and
        then the run stops with a :class:`CouplingError` naming the scheme, the time and the residual.
        Returns the report of the last accepted step."""
        clock = time.perf_counter
        c0 = clock()
        self._transfer("waves", "tendon")
        self._transfer("waves", "hull")
        c1 = clock()
        try:
            rep = algo.step(t, h)
        except FmuError as exc:
            # a body refused the step (fmi2Discard: its Newton iteration, or a state out of the
            # model's range): retry smaller too; what persists on the smallest step is reported as is
            if depth < max_halvings and exc.status == "DISCARD":
                rep = None
                diag["body_retries"] = diag.get("body_retries", 0) + 1
            else:
                raise
        c2 = clock()
        self.timing["master"] += c1 - c0
        self.timing["coupling"] += c2 - c1
        if rep is None or not rep.converged:
            if depth >= max_halvings:
                raise CouplingError(scheme, t, h, rep.residual, rep.tolerance, diag.get("residual_unit_short", ""))
            diag["retried_steps"] = diag.get("retried_steps", 0) + 1
            diag["smallest_step_s"] = min(diag.get("smallest_step_s", h), h / 2)
            self._advance(algo, t, h / 2, depth + 1, diag, max_halvings, scheme)
            return self._advance(algo, t + h / 2, h / 2, depth + 1, diag, max_halvings, scheme)
        self._transfer("hull", "waves")
        self._transfer("tendon", "waves")
        if self.step_waves:
            self.waves.do_step(t, h)
        self.timing["waves"] += clock() - c2
        diag["max_coupling_residual"] = max(diag["max_coupling_residual"], rep.residual)
        diag["max_gap_m"] = max(diag["max_gap_m"], float(np.max(np.abs(rep.gap))))
        diag["energy_residual_sum_J"] += rep.energy_residual
        diag["energy_residual_abs_sum_J"] += abs(rep.energy_residual)
        diag["corrector_iterations"] += rep.iterations
        self._res2 += rep.residual**2
        self._n_acc += 1
        return rep

    def _shape_recorder(self, H):
        """The tendon's deflected shape every ``run.shape_interval`` seconds, to ``tendon_shape.csv`` in
        long format (time_s, node, height_m, lateral_m): one row per node and instant."""
        interval = float(self.sc["run"]["shape_interval"])
        if not interval or self.out_dir is None:
            return None, 0
        return TendonShapeRecorder(self.out_dir / "tendon_shape.csv", self.tendon, self.NT), \
            max(1, int(round(interval / H)))

    # ------------------------------------------------------------------ run
    def run(self) -> RunResult:
        sc, run = self.sc, self.sc["run"]
        H = float(run["macro_step"])
        n_steps = int(round(run["duration"] / H))
        every = max(1, int(round(run["output_interval"] / H)))
        tl = sc["tendon"]["length"]
        t_wall0 = time.perf_counter()
        recorder = None
        t_now = 0.0
        diag = {"residual_unit": "", "max_coupling_residual": 0.0, "rms_coupling_residual": 0.0, "max_gap_m": 0.0,
                "energy_residual_sum_J": 0.0, "energy_residual_abs_sum_J": 0.0, "corrector_iterations": 0,
                "macro_steps": 0, "retried_steps": 0, "body_retries": 0, "smallest_step_s": H,
                "wave_evaluation": run["wave_evaluation"]}
        status, message = "completed", ""
        self._open()
        try:
            self._check_interfaces()
            coupling = resolve_coupling(sc)
            diag["coupling_scheme"] = coupling
            if coupling == JACOBI:
                self._connections(jacobi=True)
                self.step_waves = True
                self.hull_mode = "prescribed"
                self._initialize(hold=H / 2)
                if self.out_dir is not None:
                    self.out_dir.mkdir(parents=True, exist_ok=True)
                    recorder = CsvRecorder(self.out_dir / "timeseries.csv", COLUMNS)
                for t_now in self._jacobi_steps(n_steps, H, every, recorder, diag):
                    pass
                self.timing.pop("coupling", None)
            else:
                self._connections()
                scheme = ALGORITHMS.get(coupling)
                if scheme is None:
                    raise InterfaceError(f"unknown coupling scheme {coupling!r}: choose one of {', '.join(ALGORITHMS)}")
                motion = issubclass(scheme, MotionForceNewton)
                self.hull_mode = "prescribed" if motion else "free"
                diag["residual_unit_short"] = "N " if motion else "m/s "
                lam0 = self._initialize()
                hull_extra = ["hinge_x", "hinge_y", "pitch", "cm_y"]
                hull_body = FmuMotionBody(self.hull, extra=hull_extra) if motion else FmuForceBody(self.hull, hull_extra)
                tendon_body = FmuForceBody(self.tendon, extra=["probe_y", "setdown"])
                options = {"beta": run["coupling_beta"], "iterations": run["coupling_iterations"]}
                if motion:
                    options["rel_tol"] = run["coupling_rel_tol"]
                elif coupling == "ijcsa":
                    options["tol"] = run["coupling_joint_tol"]
                algo = make_algorithm(coupling, hull_body, tendon_body, lam0, **options)
                if self.out_dir is not None:
                    self.out_dir.mkdir(parents=True, exist_ok=True)
                    recorder = CsvRecorder(self.out_dir / "timeseries.csv", COLUMNS)
                eta_port = self.hull.port(["sea_eta"]) if self.local["hull"] else self.waves.port(["eta"])
                first = self.hull.get(["hinge_x", "hinge_y", "pitch", "cm_y"])
                tfirst = self.tendon.get(["probe_y", "setdown"])
                row = {"time_s": 0.0, "hull_surge_m": first["hinge_y"], "hull_heave_m": first["hinge_x"] - tl,
                       "hull_pitch_rad": first["pitch"], "top_tension_N": lam0[0], "eta_m": 0.0,
                       "tendon_surge_282m_m": tfirst["probe_y"], "hinge_fy_N": lam0[1],
                       "hull_cm_surge_m": first["cm_y"], "setdown_m": tfirst["setdown"], "joint_residual_m_s": 0.0,
                       "force_residual_N": 0.0, "energy_residual_J": 0.0}
                if recorder:
                    recorder.write(row)
                shapes, shape_every = self._shape_recorder(H)
                if shapes:
                    shapes.snapshot(0.0)
                progress = Progress(self.label, n_steps * H, enabled=self.progress_enabled)
                self._res2 = 0.0
                self._n_acc = 0
                clock = time.perf_counter
                for n in range(n_steps):
                    t = n * H
                    t_now = t
                    rep = self._advance(algo, t, H, 0, diag, run["coupling_max_halvings"], coupling)
                    c3 = clock()
                    t_now = (n + 1) * H
                    if recorder and (n + 1) % every == 0:
                        hx = hull_body.read_extra()
                        tx = tendon_body.read_extra()
                        recorder.write({"time_s": t_now, "hull_surge_m": hx["hinge_y"], "hull_heave_m": hx["hinge_x"] - tl,
                                        "hull_pitch_rad": hx["pitch"], "top_tension_N": rep.force[0],
                                        "eta_m": eta_port.read()[0],
                                        "tendon_surge_282m_m": tx["probe_y"], "hinge_fy_N": rep.force[1],
                                        "hull_cm_surge_m": hx["cm_y"], "setdown_m": tx["setdown"],
                                        "joint_residual_m_s": 0.0 if motion else rep.residual,
                                        "force_residual_N": rep.residual if motion else 0.0,
                                        "energy_residual_J": rep.energy_residual})
                    if shapes and (n + 1) % shape_every == 0:
                        shapes.snapshot(t_now)
                    self.timing["master"] += clock() - c3
                    progress.update(t_now)
                diag["macro_steps"] = n_steps
                diag["residual_unit"] = "N (force residual |R - lam|)" if motion else "m/s (joint residual |g|)"
                diag["rms_coupling_residual"] = math.sqrt(self._res2 / max(self._n_acc, 1))
                progress.update(t_now, force=True)
                progress.done()
        except FmuError as exc:
            status, message = "failed", f"run stopped at t = {t_now:g} s: {exc}"
        except CouplingError as exc:
            status, message = "failed", f"run stopped at t = {t_now:g} s: {exc}"
        finally:
            if "hull_body" in locals():
                self.timing["hull"] = hull_body.time
                self.timing["tendon"] = tendon_body.time
                # what the coupling loop spent outside the two FMUs is the master's
                self.timing["master"] += self.timing.pop("coupling") - hull_body.time - tendon_body.time
            if recorder:
                recorder.close()
            if "shapes" in locals() and shapes:
                shapes.close()
            for name, s in self.slaves.items():
                # of each FMU's time, what its physics took (the rest is FMI and adapter overhead)
                if s.has("physics_wall_time") and not s._fatal:
                    try:
                        self.timing[f"{name}_physics"] = float(s.get(["physics_wall_time"])["physics_wall_time"])
                    except FmuError:
                        pass
                s.close()
        wall = time.perf_counter() - t_wall0
        self.timing = {k: v for k, v in self.timing.items() if v is not None}
        result = RunResult(status, self.out_dir, t_now, wall, message, diag, self.timing)
        if self.out_dir is not None:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            write_run_json(self.out_dir / "run.json", self.sc, result,
                           {"solver": "cosimulation", "fmus": {k: str(v) for k, v in self.paths.items()}})
        return result
