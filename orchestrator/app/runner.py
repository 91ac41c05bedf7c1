"""Run a scenario end to end: make sure the FMUs exist, run the co-simulation or the monolithic reference,
write the result folder (``timeseries.csv``, ``run.json``)."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

from fmus.common.checks import ModelAssumptionError
from orchestrator.app import build as _build
from orchestrator.app.results import write_run_json
from orchestrator.engine.cosimulation import CoSimulation
from orchestrator.engine.observers import FaceCrossingObserver, ProgressObserver, TimeSeriesObserver
from orchestrator.engine.outputs import columns
from orchestrator.engine.run_loop import RunResult, end_status, run_loop
from orchestrator.engine.system import fmu_paths

__all__ = ["ensure_fmus", "run_scenario", "default_out_dir", "fmu_paths", "check_fmus", "FmuMismatchError",
           "prepare_out_dir", "OutDirError", "RESULT_FILES", "check_fmu_files", "FmuFileError"]



def fmu_cache_dir() -> Path:
    """Where runs keep the FMUs they build, whatever the working folder: ``fmus/`` in the user's
    tlp-cosim cache (``$TLP_COSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/tlp-cosim``, else
    ``~/.cache/tlp-cosim``, as for the compiled kernels), one folder per version of the sources."""
    from fmus.common.jit import cache_root
    return cache_root() / "fmus" / _build.source_hash()[:12]


def build_dir_for(config: _build.BuildConfig, base: Path | None = None) -> Path:
    base = fmu_cache_dir() if base is None else Path(base)
    if config == _build.BuildConfig():
        return base / "fmus"
    return base / f"fmus-n{config.tendon_nodes}-s{config.hull_strips}"


def ensure_fmus(config: _build.BuildConfig, base: Path | None = None, log=print) -> Path:
    """The folder of FMUs built for ``config`` under ``base`` (default: :func:`fmu_cache_dir`); (re)built
    when missing or older than the sources."""
    out = build_dir_for(config, base)
    why = _build.build_problem(out, config)
    if why:
        # a damaged FMU (one overwritten by hand or by another tool) is rebuilt, not used, and said so
        log(f"building FMUs for {config.tendon_nodes} tendon nodes and {config.hull_strips} hull strips in {out}"
            + ("" if why == "no build here" else f" ({why})"))
        _build.build_all(out, config, log=log)
    return out


class FmuMismatchError(ValueError):
    """FMUs given with --fmu-dir that were built for other sizes or from other sources."""


class FmuFileError(ValueError):
    """An FMU file that is not one: truncated, not a zip archive, without a readable model description."""


def check_fmu_files(paths: dict) -> None:
    """Every FMU of ``paths`` opens and has a model description an FMI importer can read; else
    :class:`FmuFileError` naming the file and what is wrong with it (before any is loaded)."""
    import zipfile

    from fmpy import read_model_description
    for kind, path in paths.items():
        try:
            with zipfile.ZipFile(path) as z:
                bad = z.testzip()
            if bad is not None:
                raise FmuFileError(f"{path}: a damaged member {bad}")
            read_model_description(str(path))
        except FmuFileError:
            raise
        except zipfile.BadZipFile as exc:
            raise FmuFileError(f"{path}: not an FMU (not a zip archive: {exc})") from None
        except OSError as exc:
            raise FmuFileError(f"{path}: cannot be read: {exc.strerror or exc}") from None
        except Exception as exc:  # noqa: BLE001 - fmpy raises plain Exception and lxml errors
            raise FmuFileError(f"{path}: not a valid FMU ({' '.join(str(exc).split())[:200]})") from None


def check_fmus(paths: dict, sc) -> None:
    """Refuse FMUs built for other node or strip counts than the scenario's, or from other sources
    than this checkout (their physics package carries the sources' hash): one line each."""
    from fmpy import read_model_description
    want = {"tendon": ("node", sc["build"]["tendon_nodes"], "build.tendon_nodes"),
            "hull": ("strip", sc["build"]["hull_strips"], "build.hull_strips")}
    for kind, path in paths.items():
        pkg = _build.fmu_package(path)
        if pkg is not None and pkg != _build.package_name():
            raise FmuMismatchError(f"{path} was built from other sources ({pkg}) than this checkout "
                                   f"({_build.package_name()}): rebuild with 'tlp-cosim build --out {Path(path).parent}'")
        if kind in want:
            prefix, n, key = want[kind]
            names = {v.name for v in read_model_description(str(path)).modelVariables}
            have = sum(1 for nm in names if nm.startswith(f"{prefix}[") and nm.endswith(".u"))
            if have != n:
                raise FmuMismatchError(f"{path} has {have} {prefix}s but the scenario has {key} = {n}: "
                                       f"rebuild with 'tlp-cosim build --tendon-nodes "
                                       f"{sc['build']['tendon_nodes']} --hull-strips {sc['build']['hull_strips']} "
                                       f"--out {Path(path).parent}'")


def default_out_dir(sc, solver: str) -> Path:
    """``results/<scenario>_<tendon or mono>_<forcing>_hs<Hs>_seed<seed>-<hash>``: the hash (the first 8 hex
    digits of the resolved scenario's SHA-256) tells apart runs that differ in any other setting (the
    step, the duration, a tendon key), so that they never share a folder."""
    w, r, t = sc["waves"], sc["run"], sc["tendon"]
    tag = "mono" if solver == "monolithic" else t["model"]
    return Path("results") / f"{sc.name}_{tag}_{r['forcing']}_hs{w['Hs']:g}_seed{w['seed']}-{sc.identity()[:8]}"


RESULT_FILES = ("timeseries.csv", "tendon_shape.csv", "run.json", "results.nc", "summary.png", "elevation.csv",
                "tendon_loads.png")
"""What a run writes into its folder: a new run removes them first, so that nothing of an earlier
run is ever read as this one's."""


class FmuLoadError(RuntimeError):
    """FMUs that would not load or initialise: a fault of the setup, before any step (one line)."""


class OutDirError(OSError):
    """A result folder that cannot be written: one line that names it."""


def prepare_out_dir(out: Path) -> None:
    """Make ``out`` ready for a new run's files, or raise :class:`OutDirError` saying why not: it is
    a file, lies under a file, is read-only (before any FMU is loaded)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=out).close()      # a private name: nothing planted there is followed
        for name in RESULT_FILES:
            (out / name).unlink(missing_ok=True)
    except OSError as exc:
        raise OutDirError(f"result folder {out}: cannot be written: {exc.strerror or exc}") from None


def run_monolithic(sc, out_dir: Path | None, progress: bool = True, dt: float | None = None) -> RunResult:
    """The monolithic reference (``orchestrator.reference.monolithic``) through the same run loop and
    observers as the co-simulation: the same ``timeseries.csv``."""
    from orchestrator.reference.monolithic import MonolithicSystem, MonolithicTLP
    r, tendon = sc["run"], sc["tendon"]
    t0 = time.perf_counter()
    model = MonolithicTLP.from_scenario(sc, dt=dt)
    system = MonolithicSystem(model, tendon["probe_height"])
    n = int(round(r["duration"] / model.dt))
    cols = columns(tendon["probe_height"])
    faces = FaceCrossingObserver()
    obs = [ProgressObserver(f"{sc.name} monolithic", n * model.dt, enabled=progress), faces]
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        obs.insert(0, TimeSeriesObserver(out_dir / "timeseries.csv", cols,
                                         int(round(r["output_interval"] / model.dt)), tendon["length"]))
    end = run_loop(system, n, model.dt, obs, stop_on=(ModelAssumptionError,))
    status, message = end_status(end)
    return RunResult(status, out_dir, end.time, time.perf_counter() - t0, message, system.diag, {}, cols,
                     {"solver": "monolithic", "face_crossings": faces.record()})


MONOLITHIC_IGNORES = {
    "run": ("coupling", "coupling_iterations", "allow_unstable_coupling", "coupling_rel_tol", "coupling_joint_tol",
            "coupling_beta", "coupling_max_halvings", "wave_evaluation", "shape_interval"),
    "hull": ("max_substep", "hht_alpha"),
    "tendon": ("max_substep", "rayleigh_beta"),
}
"""The keys the monolithic reference does not read: the co-simulation's coupling and the FMUs' own
integrators (it integrates the whole system with one step, run.macro_step, without structural
damping), and the tendon snapshots, which it does not write."""


def check_monolithic_keys(sc) -> None:
    """Refuse, naming the key, a setting the monolithic reference would accept and ignore."""
    from orchestrator.app.scenario import DEFAULTS
    for section, keys in MONOLITHIC_IGNORES.items():
        for k in keys:
            if sc[section][k] != DEFAULTS[section][k]:
                raise ValueError(f"{section}.{k} = {sc[section][k]!r} is not used by the monolithic reference "
                                 f"(--solver monolithic): leave it at its default {DEFAULTS[section][k]!r}, or run the "
                                 "co-simulation")


def run_scenario(sc, out_dir=None, solver: str = "cosim", fmu_dir=None, progress: bool = True,
                 build_base: Path | None = None, log=print) -> RunResult:
    """Run ``sc`` with ``solver`` ('cosim' or 'monolithic'); write to ``out_dir`` (None: nothing written)."""
    out = Path(out_dir) if out_dir is not None else None
    if solver not in ("cosim", "monolithic"):
        raise ValueError(f"unknown solver {solver!r}: choose 'cosim' or 'monolithic'")
    if solver == "monolithic":
        check_monolithic_keys(sc)
    if out is not None:
        prepare_out_dir(out)
    res = run_monolithic(sc, out, progress) if solver == "monolithic" else \
        _run_cosimulation(sc, out, fmu_dir, progress, build_base, log)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_run_json(out / "run.json", sc, res)
    return res


def cache_unwritable(folder: Path) -> str:
    """Why the kernel cache ``folder`` cannot be written ('' when it can), as the FMUs will find it."""
    from fmus.common.jit import _writable
    status = _writable(Path(folder))
    return "" if status == "cached" else status.removeprefix("not cached: ")


def _run_cosimulation(sc, out, fmu_dir, progress, build_base, log) -> RunResult:
    from orchestrator.app.warmup import warm_kernels
    cfg = _build.BuildConfig(sc["build"]["tendon_nodes"], sc["build"]["hull_strips"])
    if fmu_dir is not None:
        d = Path(fmu_dir)
        if not d.is_dir():
            raise FileNotFoundError(f"--fmu-dir {d}: no such folder")
        paths = fmu_paths(d, sc["tendon"]["model"])
        check_fmu_files(paths)
        check_fmus(paths, sc)
    else:
        paths = fmu_paths(ensure_fmus(cfg, build_base, log=log), sc["tendon"]["model"])
        check_fmu_files(paths)
    cache = _build.kernel_cache_dir(paths["hull"])
    if cache is not None and (why := cache_unwritable(cache)):
        log(f"warning: {why}: the FMUs compile their physics kernels again in every run (about 20 s each, "
            "several times the time of a short run); set TLP_COSIM_CACHE_DIR to a writable folder")
    else:
        # before the run, in parallel and with its own progress line: the run's rate is then its own
        warm_kernels(sc, paths, log=log, progress=progress)
    return CoSimulation(sc, paths, out, progress=progress).run()
