"""Compile the FMUs' physics kernels before a run, in parallel, with a progress line.

The FMUs' kernels are numba functions compiled on first call and cached per version of their sources
(``fmus/common/jit.py``). Left to the run, the compile happens inside its first steps: 20 to 70 s with
no word on the console, a progress rate of 0.1 sim-s/s and no ETA. Here, when this machine has no
cache for the FMUs' sources, three child processes compile at once (numba compiles one function at a
time under the GIL, so processes are how it compiles in parallel; the FMUs of a build share one copy
of the package, compiled once): one drives the hull FMU in each hinge mode (with its own sea only
beside the spring), one the tendon FMU with its own sea and the waves FMU, a few steps each through
FMI, and one compiles this project's own copy of the kernels the master calls after a run (the
modes). Meanwhile this process prints

    compiling the physics kernels (once per version of the sources): 12 s of about 20 s

The run that follows loads every kernel from the cache, so its rate and ETA are the run's own. The
warm-up is best effort: a child that fails leaves what it could not compile to the run itself (which
then reports any real error as usual). The time the last compile took on this machine is kept beside
the cache, for the "about".
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["warm_kernels", "warm_for", "compile_estimate"]

DEFAULT_ESTIMATE_S = 30.0
"""The compile time quoted before this machine has measured one [s] (20 s quiet, 60-75 s under load on
the 2-core machine the docs were measured on)."""

_ESTIMATE_FILE = "last_compile_seconds.json"


def compile_estimate(cache: Path) -> float:
    """The last compile's wall time on this machine [s] (``cache``: the kernel cache's parent), or
    :data:`DEFAULT_ESTIMATE_S`."""
    try:
        return float(json.loads((Path(cache) / _ESTIMATE_FILE).read_text())["seconds"])
    except (OSError, ValueError, KeyError, TypeError):
        return DEFAULT_ESTIMATE_S


def _remember(cache: Path, seconds: float) -> None:
    try:
        (Path(cache) / _ESTIMATE_FILE).write_text(json.dumps({"seconds": round(seconds, 1)}))
    except OSError:
        pass            # an estimate is a courtesy: a read-only cache was warned about already


def warm_kernels(sc, paths: dict, log=print, progress: bool = True, stream=None) -> float | None:
    """Compile the kernels of the FMUs in ``paths`` ({"hull", "tendon", "waves"}: files) for scenario
    ``sc`` if this machine has not cached them; returns the seconds it took, or None when they were
    cached already (nothing is started). ``log`` gets the one line that says so; ``progress`` adds the
    elapsed time against the estimate on ``stream`` (stderr), refreshed every second."""
    from orchestrator.app import build as _build
    cache = _build.kernel_cache_dir(paths["hull"])
    if cache is None or _build.kernels_cached(paths["hull"]):
        return None
    about = compile_estimate(cache.parent)
    log(f"compiling the physics kernels (numba; once per version of the sources, about {about:.0f} s on this "
        f"machine; cached in {cache.parent})")
    stream = stream or sys.stderr
    tty = progress and hasattr(stream, "isatty") and stream.isatty()
    data = json.dumps({"scenario": sc.data, "origin": sc.origin,
                       "paths": {k: str(v) for k, v in paths.items()}})
    t0 = time.perf_counter()
    children = [subprocess.Popen([sys.executable, "-c", "from orchestrator.app.warmup import _child; _child()",
                                  role], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL, text=True)
                for role in ("hull", "tendon", "master")]
    for c in children:
        try:
            c.stdin.write(data)
            c.stdin.close()
        except OSError:
            pass
    last = 0.0
    try:
        while any(c.poll() is None for c in children):
            time.sleep(0.2)
            wall = time.perf_counter() - t0
            if progress and wall - last >= (1.0 if tty else 10.0):
                last = wall
                msg = f"compiling the physics kernels (once per version of the sources): {wall:.0f} s of about {about:.0f} s"
                stream.write(("\r" + msg) if tty else (msg + "\n"))
                stream.flush()
    except BaseException:
        for c in children:
            c.kill()
        raise
    finally:
        if tty:
            stream.write("\n")
            stream.flush()
    wall = time.perf_counter() - t0
    if _build.kernels_cached(paths["hull"]):
        _remember(cache.parent, wall)
    return wall


def warm_for(scenarios, fmu_dir, log=print) -> None:
    """:func:`warm_kernels` before a campaign's workers start (each would otherwise compile the same
    kernels at once): with a beam scenario of ``scenarios`` where there is one (its kernels include
    the spring's)."""
    from orchestrator.app.runner import fmu_paths
    scenarios = list(scenarios)
    if not scenarios:
        return
    sc = next((s for s in scenarios if s["tendon"]["model"] == "beam"), scenarios[0])
    warm_kernels(sc, fmu_paths(Path(fmu_dir), sc["tendon"]["model"]), log=log)


def _child() -> None:
    """A warm-up process: ``sys.argv[1]`` is the role (hull, tendon or master), stdin the scenario and
    the FMU files."""
    role = sys.argv[1]
    doc = json.loads(sys.stdin.read())
    from fmus.common.hinge import HINGE_MODES
    from orchestrator.app.limits import static_top_tension
    from orchestrator.app.scenario import scenario_from_data
    from orchestrator.engine.initialise import hull_fmu_parameters
    sc = scenario_from_data(doc["scenario"], doc["origin"])
    h = float(sc["run"]["macro_step"])
    if role == "master":
        # this project's own copy of the physics, which the master calls after a run (the modes that
        # set the figures' PSD segments) and the monolithic reference runs
        from orchestrator.reference.modes import natural_modes
        try:
            natural_modes(sc, 1)
        except Exception:  # noqa: BLE001 - best effort, as the FMUs' warm-up
            pass
        os._exit(0)
    sea = {"local_waves": True, **sc.waves_fmu_parameters("waves_")}
    height = float(sc["tendon"]["length"])
    tension = static_top_tension(sc)
    if role == "hull":
        # the wave kernels are the tendon's child's (the hull's own take longest): the hull takes its sea
        # only beside the spring, which has none
        own_sea = sea if sc["tendon"]["model"] == "spring" else {}
        for mode in HINGE_MODES:
            _drive(doc["paths"]["hull"], {**hull_fmu_parameters(sc, mode), **own_sea, "initial_hinge_height": height},
                   {"hinge_fx": tension, "hinge_fy": 0.0, "hinge_x_end": height, "hinge_y_end": 0.0,
                    "hinge_vx_end": 0.0, "hinge_vy_end": 0.0}, h)
    else:
        _drive(doc["paths"]["tendon"], {**sc.tendon_parameters(), **sea}, {"hinge_fx": tension, "hinge_fy": 0.0}, h)
        # and the waves FMU: the elevation the hull takes at its waterline, the kinematics at stations
        _drive(doc["paths"]["waves"], sc.waves_fmu_parameters(), {}, h)
    os._exit(0)        # past the FMUs' teardown: the warm-up's work is in the cache


def _drive(path, parameters, inputs, h, steps: int = 3) -> None:
    from orchestrator.engine.slave import Slave
    s = Slave(path, "warmup")
    try:
        s.initialize(0.0, parameters, inputs=inputs)
        for k in range(steps):
            s.do_step(k * h, h)
        s.get_state()
    except Exception:  # noqa: BLE001 - best effort: the run compiles what is left and reports real errors
        pass
    finally:
        try:
            s.close()
        except Exception:  # noqa: BLE001
            pass
