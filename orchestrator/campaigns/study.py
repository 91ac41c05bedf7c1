"""A study: a list of runs (a preset plus overrides, once per tendon model) defined as data, run in
parallel processes, each into its own result folder.

The paper's study is ``orchestrator/campaigns/studies/paper.toml``; a user's TOML file
of the same form works too. Each run is an independent co-simulation (its
FMUs in its own process), so a failed run (the hull flooding, the tendon
going slack) is recorded with its message and the others go on.
"""
from __future__ import annotations

import concurrent.futures as cf
import copy
import multiprocessing
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from orchestrator.app import toml_io
from orchestrator.app.atomic import write_json
from orchestrator.app.scenario import ScenarioError, load_scenario, unused_tendon_keys

__all__ = ["RunSpec", "Study", "load_study", "run_study", "RunRecord"]

_RUN_KEYS = {"id", "preset", "forcing", "Hs", "seed", "overrides", "duration", "quick_duration"}
_SETTINGS = ("free_duration", "waves_duration", "transient", "psd_segment", "jobs")


@dataclass
class RunSpec:
    """One run of a study: ``key`` names its result folder (``<id>-<tendon>``)."""
    id: str
    tendon: str
    scenario: object          # a resolved Scenario
    forcing: str

    @property
    def key(self) -> str:
        return f"{self.id}-{self.tendon}"

    @property
    def duration(self) -> float:
        return float(self.scenario["run"]["duration"])


@dataclass
class Study:
    name: str
    description: str
    settings: dict
    free_offset: float
    shape_fractions: list
    runs: list[RunSpec] = field(default_factory=list)

    def get(self, run_id: str, tendon: str = "beam") -> RunSpec | None:
        for r in self.runs:
            if r.id == run_id and r.tendon == tendon:
                return r
        return None


def _read_study(source: str) -> tuple[dict, str]:
    path = Path(source)
    names = sorted(p.name[:-5] for p in resources.files("orchestrator.campaigns.studies").iterdir() if p.name.endswith(".toml"))
    if source in names:
        return toml_io.loads(resources.files("orchestrator.campaigns.studies").joinpath(f"{source}.toml").read_text()), \
            f"study {source}"
    if not path.is_file():
        raise ScenarioError(f"unknown study {source!r}: give one of ({', '.join(names)}) or a .toml file")
    try:
        return toml_io.loads(path.read_text()), str(path)
    except toml_io.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: malformed TOML: {exc}") from None


def _merge(a: dict, b: dict) -> dict:
    out = copy.deepcopy(a)
    for section, values in b.items():
        out.setdefault(section, {}).update(values)
    return out


def load_study(source: str = "paper", quick: bool = False) -> Study:
    """The study ``source`` (a name under orchestrator/campaigns/studies or a TOML file), its durations from
    ``[default]`` or, with ``quick``, from ``[quick]``; every run's scenario resolved and checked."""
    raw, origin = _read_study(source)
    head = raw.get("study", {})
    settings = dict(raw.get("quick" if quick else "default", {}))
    missing = [k for k in _SETTINGS if k not in settings]
    if missing:
        raise ScenarioError(f"{origin}: [{'quick' if quick else 'default'}] lacks {', '.join(missing)}")
    models = head.get("tendon_models", ["beam"])
    common = head.get("overrides", {})
    st = Study(name=head.get("name", Path(origin).stem), description=head.get("description", ""),
               settings=settings, free_offset=float(head.get("free_offset", 1.0)),
               shape_fractions=list(head.get("shape_fractions", [0.5, 1.0])))
    seen = set()
    for entry in raw.get("run", []):
        unknown = set(entry) - _RUN_KEYS
        if unknown:
            raise ScenarioError(f"{origin}: run {entry.get('id', '?')}: unknown keys {', '.join(sorted(unknown))}; "
                                f"allowed {', '.join(sorted(_RUN_KEYS))}")
        if "id" not in entry or "preset" not in entry:
            raise ScenarioError(f"{origin}: every [[run]] needs an id and a preset")
        if entry["id"] in seen:
            raise ScenarioError(f"{origin}: run id {entry['id']!r} given twice")
        seen.add(entry["id"])
        forcing = entry.get("forcing", "all")
        free = forcing == "none"
        duration = settings["free_duration"] if free else settings["waves_duration"]
        duration = entry.get("quick_duration" if quick else "duration", duration)
        run = {"forcing": forcing, "duration": float(duration),
               "initial_offset": st.free_offset if free else 0.0}
        ov = _merge(common, {"run": run})
        if "Hs" in entry:
            ov = _merge(ov, {"waves": {"Hs": float(entry["Hs"])}})
        if "seed" in entry:
            ov = _merge(ov, {"waves": {"seed": int(entry["seed"])}})
        ov = _merge(ov, entry.get("overrides", {}))
        base = load_scenario(entry["preset"])
        for model in models:
            # the study's common overrides are for every model: a [tendon] key that this model does not
            # read (the beam's max_substep for the spring) is left out for it, not refused
            own = copy.deepcopy(ov)
            common_tendon = set(common.get("tendon", {})) - set(entry.get("overrides", {}).get("tendon", {}))
            for k in common_tendon & unused_tendon_keys(model):
                own.get("tendon", {}).pop(k, None)
            sc = base.with_overrides(_merge(own, {"tendon": {"model": model}}))
            if model == "beam" and not free:
                sc = sc.with_overrides({"run": {"shape_interval": 1.0}})
            st.runs.append(RunSpec(entry["id"], model, sc, forcing))
    if not st.runs:
        raise ScenarioError(f"{origin}: no [[run]] entries")
    return st


@dataclass
class RunRecord:
    """What a study keeps of one run (also written to ``<out>/runs/<key>/run.json`` by the run)."""
    key: str
    status: str
    message: str
    end_time: float
    wall_time: float
    out_dir: str

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def _run_one(spec_sc_data, origin, key, out_dir, fmu_dir) -> dict:
    # in a worker process: rebuild the Scenario from plain data (picklable everywhere)
    from orchestrator.app.runner import run_scenario
    from orchestrator.app.scenario import Scenario
    sc = Scenario(spec_sc_data, origin)
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    # written in a private folder (no planted name is followed), then moved in whole
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.partial-", dir=out_dir.parent))
    try:
        res = run_scenario(sc, tmp, fmu_dir=fmu_dir, progress=False, log=lambda *_: None)
        if not res.extra.get("setup_failed"):
            # results.nc as `run` writes it; the report draws the figures, so no summary.png per run
            from orchestrator.app.api import write_result_files
            write_result_files(tmp, res, figure=False)
        if out_dir.is_symlink() or out_dir.is_file():
            out_dir.unlink()
        elif out_dir.exists():
            shutil.rmtree(out_dir)
        os.rename(tmp, out_dir)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return RunRecord(key, res.status, res.message, res.end_time, res.wall_time, str(out_dir)).as_dict()


def run_study(study: Study, out: Path, jobs: int | None = None, fmu_dirs: dict | None = None, log=print) -> list[RunRecord]:
    """Run every run of ``study`` into ``out/runs/<key>``, ``jobs`` at a time in worker processes
    (longest first). ``fmu_dirs`` maps (tendon_nodes, hull_strips) to a folder of built FMUs."""
    from orchestrator.app import build as _build
    from orchestrator.app.runner import ensure_fmus
    from orchestrator.app.warmup import warm_for
    out = Path(out)
    jobs = int(jobs or study.settings.get("jobs", 1))
    if jobs < 1:
        raise ValueError(f"jobs = {jobs}: must be >= 1")
    fmu_dirs = dict(fmu_dirs or {})
    for r in study.runs:
        cfg = (r.scenario["build"]["tendon_nodes"], r.scenario["build"]["hull_strips"])
        if cfg not in fmu_dirs:
            fmu_dirs[cfg] = ensure_fmus(_build.BuildConfig(*cfg), log=log)
    # once here, not in every worker at the same time
    for cfg, d in fmu_dirs.items():
        warm_for([r.scenario for r in study.runs
                  if (r.scenario["build"]["tendon_nodes"], r.scenario["build"]["hull_strips"]) == cfg], d, log=log)
    order = sorted(study.runs, key=lambda r: -r.duration * (2 if r.tendon == "beam" else 1))
    records: dict[str, RunRecord] = {}
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        futures = {}
        for r in order:
            cfg = (r.scenario["build"]["tendon_nodes"], r.scenario["build"]["hull_strips"])
            fut = pool.submit(_run_one, r.scenario.data, r.scenario.origin, r.key, out / "runs" / r.key,
                              str(fmu_dirs[cfg]))
            futures[fut] = r
        for i, fut in enumerate(cf.as_completed(futures), start=1):
            r = futures[fut]
            try:
                rec = RunRecord(**fut.result())
            except Exception as exc:   # a worker that died: record it, the others go on
                rec = RunRecord(r.key, "failed", f"worker error: {exc}", 0.0, 0.0, str(out / "runs" / r.key))
            records[r.key] = rec
            note = "" if rec.status == "completed" else f" ({rec.message.splitlines()[0][:120]})"
            log(f"[{i}/{len(order)}] {r.key}: {rec.status} at t = {rec.end_time:g} s, "
                f"{rec.wall_time:.0f} s wall, {time.perf_counter() - t0:.0f} s elapsed{note}")
    result = [records[r.key] for r in study.runs]
    (out / "runs").mkdir(parents=True, exist_ok=True)
    write_json(out / "runs" / "index.json", [r.as_dict() for r in result], indent=2)
    return result
