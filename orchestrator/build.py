"""Build every FMU of the project with pythonfmu into one folder.

Each FMU bundles the whole ``fmus`` package (pure Python, a few hundred
kilobytes), so any set of our FMUs can share one process: whichever FMU is
loaded first provides ``fmus`` to the others, and since they were built from
the same sources (``build-info.json`` records their hash) it is the same code.
"""
from __future__ import annotations

import hashlib
import json
import shutil
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import fmus

FMUS_DIR = Path(fmus.__file__).resolve().parent
DEFAULT_OUT = Path("build") / "fmus"

# FMU options: state get/set so a master can roll back; serialisation for saving runs.
_FMU_OPTIONS = dict(canGetAndSetFMUstate=True, canSerializeFMUstate=True)


@dataclass(frozen=True)
class BuildConfig:
    """Sizes fixed when the FMUs are built (FMI variables are scalars, declared once).

    tendon_nodes : int
        Tendon nodes that carry wave loads (the anchor node excluded), >= 2.
    hull_strips : int
        Strips of the hull column for Morison loads, >= 1.
    """

    tendon_nodes: int = 50
    hull_strips: int = 10

    @property
    def n_stations(self) -> int:
        return self.tendon_nodes + self.hull_strips


@dataclass(frozen=True)
class FmuSpec:
    name: str
    script: str  # relative to the fmus package
    model_identifier: str
    init_args: Callable[[BuildConfig], dict]


FMU_SPECS = (
    FmuSpec("waves", "waves/tlp_waves_fmu.py", "TlpWaves", lambda c: {"n_stations": c.n_stations}),
    FmuSpec("beam", "tendon/tlp_tendon_beam_fmu.py", "TlpTendonBeam", lambda c: {"n_nodes": c.tendon_nodes}),
    FmuSpec("hull", "hull/tlp_hull_fmu.py", "TlpHull", lambda c: {"n_strips": c.hull_strips}),
    FmuSpec("spring", "tendon/tlp_tendon_spring_fmu.py", "TlpTendonSpring", lambda c: {"n_nodes": c.tendon_nodes}),
)


def available_specs():
    """The FMUs whose adapter script exists in this checkout."""
    return [s for s in FMU_SPECS if (FMUS_DIR / s.script).is_file()]


def source_hash() -> str:
    """SHA-256 over every source file of the ``fmus`` package (names and contents)."""
    h = hashlib.sha256()
    for f in sorted(FMUS_DIR.rglob("*.py")):
        h.update(str(f.relative_to(FMUS_DIR)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def _copy_package(dest: Path) -> Path:
    target = dest / "fmus"
    shutil.copytree(FMUS_DIR, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return target


def build_all(out_dir: Path | str = DEFAULT_OUT, config: BuildConfig = BuildConfig(),
              only=None, log=print) -> dict[str, Path]:
    """Build the FMUs into ``out_dir``; return {name: path}. Writes ``build-info.json`` beside them."""
    from pythonfmu.builder import FmuBuilder

    if config.tendon_nodes < 2 or config.hull_strips < 1:
        raise ValueError(f"build config {config}: tendon_nodes must be >= 2 and hull_strips >= 1")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    built = {}
    with tempfile.TemporaryDirectory(prefix="tlp_build_") as tmp:
        pkg = _copy_package(Path(tmp))
        doc_root = FMUS_DIR.parent / "docs" / "fmus"
        for spec in available_specs():
            if only and spec.name not in only:
                continue
            doc = doc_root / spec.name
            path = FmuBuilder.build_FMU(
                FMUS_DIR / spec.script, dest=out / f"{spec.model_identifier}.fmu",
                project_files=[pkg], documentation_folder=doc if doc.is_dir() else None,
                newargs=spec.init_args(config), **_FMU_OPTIONS)
            built[spec.name] = Path(path)
            log(f"built {spec.name:8s} -> {path}")
    info = {"config": asdict(config), "source_sha256": source_hash(),
            "fmus": {k: v.name for k, v in built.items()}}
    (out / "build-info.json").write_text(json.dumps(info, indent=2))
    return built


def needs_build(out_dir: Path | str = DEFAULT_OUT, config: BuildConfig = BuildConfig()) -> bool:
    """True when an FMU is missing, or was built from other sources or sizes."""
    out = Path(out_dir)
    try:
        info = json.loads((out / "build-info.json").read_text())
    except (OSError, ValueError):
        return True
    if info.get("source_sha256") != source_hash() or info.get("config") != asdict(config):
        return True
    return any(not (out / f"{s.model_identifier}.fmu").is_file() for s in available_specs())
