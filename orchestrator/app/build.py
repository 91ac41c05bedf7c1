"""Build every FMU of the project with pythonfmu into one folder.

Each FMU bundles the whole ``fmus`` package (pure Python, a few hundred
kilobytes) under a name of its own, ``tlp_fmus_<hash>`` with the first 12
hex digits of the sources' SHA-256 (``package_name``), its imports rewritten
to it. So an FMU runs the code packed inside it, never a ``fmus`` that the
importer happens to have imported (our own orchestrator has the checkout's),
and FMUs of two source versions can share one process; FMUs of one build
share one copy. ``build-info.json`` records the hash and the sizes.
"""
from __future__ import annotations

import hashlib
import html
import json
import os
import re
import shutil
import sys
import tempfile
import zipfile
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import fmus
from orchestrator.app.atomic import umask_mode, write_json

FMUS_DIR = Path(fmus.__file__).resolve().parent
DEFAULT_OUT = Path("build") / "fmus"

# The layout of a build (the package and script names inside the FMUs, build-info.json): a build of
# another layout is rebuilt even where the sources are the same.
BUILD_FORMAT = 3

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


FMU_INTROS = FMUS_DIR / "documentation"
"""``<fmu>.html``: the "What it models" section of each FMU's documentation (package data, so that a
non-editable install builds FMUs with their whole documentation)."""


def available_specs():
    """The FMUs whose adapter script exists in this checkout."""
    return [s for s in FMU_SPECS if (FMUS_DIR / s.script).is_file()]


def source_hash() -> str:
    """SHA-256 over every source file of the ``fmus`` package and the FMUs' documentation intros."""
    h = hashlib.sha256()
    for f in sorted(FMUS_DIR.rglob("*.py")) + sorted(FMU_INTROS.glob("*.html")):
        h.update(str(f.relative_to(FMUS_DIR.parent)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


PACKAGE_PREFIX = "tlp_fmus_"
_IMPORT = re.compile(r"^(\s*)(from|import) fmus(\.|\s|$)", re.MULTILINE)


def package_name(digest: str | None = None) -> str:
    """The name of the physics package inside the FMUs built from these sources."""
    return PACKAGE_PREFIX + (digest or source_hash())[:12]


def _not_sources(folder: str, names: list[str]) -> set[str]:
    """What :func:`_copy_package` leaves out of ``folder``: all but Python sources, subpackages and the
    FMUs' documentation intros (shutil.copytree's ``ignore``)."""
    keep_html = Path(folder).resolve() == FMU_INTROS
    return {n for n in names
            if n == "__pycache__" or n.startswith(".")
            or not ((Path(folder) / n).is_dir() or n.endswith(".py") or (keep_html and n.endswith(".html")))}


def _copy_package(dest: Path, name: str) -> Path:
    """The ``fmus`` package copied to ``dest/name``, every import of ``fmus`` rewritten to ``name``.

    Its ``__init__`` imports every module of the package when the package is first imported: the
    first FMU of a build to load brings the whole package into memory, so a later FMU of the same
    build finds every module even after the first one's extraction folder was removed (an importer
    removes it when it frees the instance)."""
    target = dest / name
    # the sources only: whatever else lies in the folder (an FMU, a user's file) is not the physics
    shutil.copytree(FMUS_DIR, target, ignore=_not_sources)
    modules = []
    for f in sorted(target.rglob("*.py")):
        text = f.read_text()
        new = _IMPORT.sub(lambda m: f"{m.group(1)}{m.group(2)} {name}{m.group(3)}", text)
        if new != text:
            f.write_text(new)
        rel = f.relative_to(target).with_suffix("")
        if rel.name != "__init__":
            modules.append(".".join(rel.parts))
    (target / "__init__.py").write_text(
        f'"""The tlp-cosim physics as packed in an FMU (package {name})."""\n'
        "import importlib as _importlib\n\n"
        f"for _name in {modules!r}:\n"
        "    _importlib.import_module(__name__ + '.' + _name)\n")
    return target


def _script_name(spec, name: str, config: "BuildConfig") -> str:
    """The module name of an FMU's adapter script: the script's name, the package's hash and the sizes
    built in, so that FMUs of two builds in one process never share an adapter (pythonfmu imports it
    by name, and the sizes are the defaults of its class)."""
    sizes = "_".join(f"{k}{v}" for k, v in sorted(spec.init_args(config).items()))
    return f"{Path(spec.script).stem}_{name[len(PACKAGE_PREFIX):]}_{sizes}"


def kernel_cache_dir(fmu: Path | str) -> Path | None:
    """Where the compiled kernels of an FMU's physics package are cached (``fmus/common/jit.py``
    names the folder after the hash of the package's files, computed here from the archive)."""
    from pathlib import PurePosixPath

    import numba

    from fmus.common.jit import cache_root
    pkg = fmu_package(fmu)
    if pkg is None:
        return None
    h = hashlib.sha256()
    with zipfile.ZipFile(fmu) as z:
        prefix = f"resources/{pkg}/"
        names = sorted(PurePosixPath(n[len(prefix):]) for n in z.namelist()
                       if n.startswith(prefix) and n.endswith(".py"))
        for rel in names:
            h.update(rel.as_posix().encode())
            h.update(z.read(prefix + rel.as_posix()))
    return cache_root() / "numba" / f"{numba.__version__}-{h.hexdigest()[:24]}"


def kernels_cached(fmu: Path | str) -> bool:
    """True when this FMU's kernels have been compiled and cached on this machine before."""
    d = kernel_cache_dir(fmu)
    return d is not None and d.is_dir() and any(d.rglob("*.nbi"))


def fmu_package(fmu: Path | str) -> str | None:
    """The physics package name inside a built FMU (None for an FMU not made by this project)."""
    with zipfile.ZipFile(fmu) as z:
        for n in z.namelist():
            parts = n.split("/")
            if len(parts) > 2 and parts[0] == "resources" and parts[1].startswith(PACKAGE_PREFIX):
                return parts[1]
    return None


_ORDER = {"parameter": 0, "calculatedParameter": 1, "input": 2, "output": 3, "local": 4}


def documentation_html(md, intro: str) -> str:
    """``documentation/index.html`` of an FMU: what it models (``intro``), what its importer needs, and
    every variable with causality, type, unit, start value and description, from its model description."""
    e = html.escape
    rows = []
    for v in sorted(md.modelVariables, key=lambda v: (_ORDER.get(v.causality, 9), v.valueReference)):
        idx = re.search(r"\[(\d+)\]", v.name)
        if idx and idx.group(1) != "1":
            continue     # arrays: the first element stands for the rest
        rows.append(f"<tr><td>{e(v.name)}</td><td>{v.causality}</td><td>{v.type}</td><td>{e(v.unit or '')}</td>"
                    f"<td>{e(str(v.start) if v.start is not None else '')}</td><td>{e(v.description or '')}</td></tr>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{e(md.modelName)}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}td,th{{border:1px solid #bbb;padding:2px 5px}}
table{{border-collapse:collapse;font-size:90%}}</style></head><body>
<h1>{e(md.modelName)}</h1>
<p><i>{e(md.description or '')}</i></p>
<h2>What it models</h2>
{intro}
<h2>What the importer needs</h2>
<p>FMI 2.0 co-simulation, made with pythonfmu {e(md.generationTool or '')}: the FMU's code runs in a Python
interpreter, the importer's own when the importer is a Python process (fmpy, libcosimpy). numpy, scipy and
numba (0.60 or newer) must be importable there; the model's own Python package is inside the FMU
(resources/, named after the hash of its sources), and the FMU runs that package, whatever else the
importer has imported. A non-Python importer needs libpython preloaded. Binaries: linux64 and win64.
Several FMUs of this project (and several instances of one) load in one process. SI units throughout.</p>
<p>The physics' hot loops are compiled by numba on first use, a few seconds, and cached per user in
<code>$TLP_COSIM_CACHE_DIR</code>, else <code>$XDG_CACHE_HOME/tlp-cosim</code>, else
<code>~/.cache/tlp-cosim</code>, keyed on the sources, so later runs load them in milliseconds whatever
folder the importer extracts the FMU to. Where that folder cannot be written the FMU compiles at every
start and runs all the same.</p>
<p>Call order: <code>fmi2FreeInstance</code> on every instance before the process ends (pythonfmu's
instances hold objects of the importer's interpreter).</p>
<p>For importers that zero the inputs before the first step (fmpy's SSP runner), set
<code>hold_inputs_until</code> to half a step: the first step then uses the values of the initialisation.</p>
<h2>Variables</h2>
<p>Arrays <code>name[i].field</code> are listed by their first element.</p>
<table><tr><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>
{chr(10).join(rows)}
</table>
<p>Source: the tlp-cosim repository (fmus/, docs/).</p>
</body></html>
"""


def add_documentation(fmu: Path, intro: str):
    """Write ``documentation/index.html`` into the FMU archive (replacing one already there)."""
    from fmpy import read_model_description
    md = read_model_description(str(fmu))
    page = documentation_html(md, intro)
    # a temporary name of its own: two builds into one folder must not write one file
    fd, tmp = tempfile.mkstemp(prefix=fmu.stem + ".", suffix=".tmp.zip", dir=fmu.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
            for item in zin.infolist():
                if not item.filename.startswith("documentation/"):
                    zout.writestr(item, zin.read(item.filename))
            zout.writestr("documentation/index.html", page)
        os.replace(tmp, fmu)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def build_all(out_dir: Path | str = DEFAULT_OUT, config: BuildConfig = BuildConfig(),
              only=None, log=print) -> dict[str, Path]:
    """Build the FMUs into ``out_dir``; return {name: path}. Writes ``build-info.json`` beside them."""
    from pythonfmu.builder import FmuBuilder

    if config.tendon_nodes < 2 or config.hull_strips < 1:
        raise ValueError(f"build config {config}: tendon_nodes must be >= 2 and hull_strips >= 1")
    out = Path(out_dir)
    if out.resolve().is_relative_to(FMUS_DIR):
        raise ValueError(f"--out {out_dir}: inside the FMUs' source package ({FMUS_DIR}), which every build "
                         "copies into its FMUs (each later build would carry the earlier ones); choose a folder "
                         "outside it, for example build/fmus")
    # two builds into one folder at once: the second waits, then finds the first's manifest (checked
    # unlocked, it saw the first's FMUs before their manifest and refused them as not ours)
    lock = _wait_for_lock(out)
    try:
        return _build_all_locked(out, config, only, log, FmuBuilder)
    finally:
        lock.release()


BUILD_LOCK_WAIT_S = 900.0
"""How long a build waits for another build of the same folder to finish [s]."""


def _wait_for_lock(out: Path):
    from orchestrator.app.ownership import FolderBusyError, FolderLock
    import time
    deadline = time.monotonic() + BUILD_LOCK_WAIT_S
    while True:
        try:
            return FolderLock(out, f"tlp-cosim build --out {out}").acquire()
        except FolderBusyError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)


def _build_all_locked(out: Path, config: BuildConfig, only, log, FmuBuilder) -> dict[str, Path]:
    files = [f"{spec.model_identifier}.fmu" for spec in available_specs()] + ["build-info.json"]
    _check_build_folder(out, files)
    out.mkdir(parents=True, exist_ok=True)
    digest = source_hash()
    with tempfile.TemporaryDirectory(prefix="tlp_build_") as tmp:
        pkg = _copy_package(Path(tmp), package_name(digest))
        sys.path.insert(0, tmp)     # pythonfmu imports the adapter, which imports the renamed package
        try:
            built = _build_each(pkg, out, config, only, log, FmuBuilder)
        finally:
            sys.path.remove(tmp)
            # what pythonfmu imported from the temporary folder must not serve a later load of an FMU
            # in this process (an FMU imports its adapter and package from its own resources)
            for name, mod in list(sys.modules.items()):
                f = getattr(mod, "__file__", None) or ""
                if f.startswith(tmp):
                    del sys.modules[name]
    try:        # a partial build (``only``) keeps the record of the FMUs it did not rebuild
        old = json.loads((out / "build-info.json").read_text())
        kept = old["sha256"] if (old.get("source_sha256"), old.get("config")) == (digest, asdict(config)) else {}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        kept = {}
    info = {"format": BUILD_FORMAT, "config": asdict(config), "source_sha256": digest, "package": package_name(digest),
            "fmus": {k: v.name for k, v in built.items()},
            "sha256": {**kept, **{v.name: file_sha256(v) for v in built.values()}}}
    write_json(out / "build-info.json", info, indent=2)
    from orchestrator.app.ownership import read_manifest, write_manifest
    earlier = read_manifest(out) or {}
    write_manifest(out, "build", set(files) | set(earlier.get("files", [])))
    return built


def _check_build_folder(out: Path, files) -> None:
    """Refuse a build folder where a file of the build's names (an FMU, ``build-info.json``) is not one this
    tool wrote (no build manifest lists it, no build record of ours is beside it): a user's own file
    there would be replaced. Other files in the folder are left alone."""
    from orchestrator.app.ownership import legacy_manifest, read_manifest
    from orchestrator.app.runner import OutDirError
    if not out.exists():
        return
    if not out.is_dir():
        raise OutDirError(f"--out {out}: cannot be written: it is a file")
    man = read_manifest(out) or legacy_manifest(out, "build-info.json", ("format", "config", "source_sha256"),
                                                "build", files)
    if man is not None and man.get("kind") != "build":
        raise OutDirError(f"--out {out}: holds the results of '{man.get('kind')}', not a build: give another folder "
                          "(nothing was changed)")
    owned = set(man["files"]) if man else set()
    in_way = [n for n in files if (out / n).exists() or (out / n).is_symlink()]
    in_way = [n for n in in_way if n not in owned]
    if in_way:
        raise OutDirError(f"--out {out}: {', '.join(in_way)} would be replaced but this tool did not build it: "
                          "move it away or give another folder (nothing was changed)")


def _build_each(pkg: Path, out: Path, config: BuildConfig, only, log, FmuBuilder) -> dict[str, Path]:
    built = {}
    for spec in available_specs():
        if only and spec.name not in only:
            continue
        # the adapter script from the renamed copy (it imports the FMU's own package), under a name
        # of its own
        script = pkg.parent / f"{_script_name(spec, pkg.name, config)}.py"
        shutil.copy(pkg / spec.script, script)
        # pythonfmu imports the script by its name: an FMU of the same build loaded earlier in this
        # process has a module of that name (its own copy, with pythonfmu's rewritten first line),
        # which would be taken instead and shift the line pythonfmu rewrites
        sys.modules.pop(script.stem, None)
        # built in a folder of this build's own, then moved in whole: another build into the same
        # folder at the same time (two runs starting together) never sees a half-written FMU
        final = out / f"{spec.model_identifier}.fmu"
        with tempfile.TemporaryDirectory(prefix=".building-", dir=out) as private:
            path = Path(FmuBuilder.build_FMU(script, dest=Path(private) / final.name, project_files=[pkg],
                                             newargs=spec.init_args(config), **_FMU_OPTIONS))
            add_documentation(path, (FMU_INTROS / f"{spec.name}.html").read_text())
            os.chmod(path, umask_mode())     # mkstemp's 0600 would keep a worker of another user out
            os.replace(path, final)
        built[spec.name] = final
        log(f"built {spec.name:8s} -> {final}")
    return built


def needs_build(out_dir: Path | str = DEFAULT_OUT, config: BuildConfig = BuildConfig()) -> bool:
    """True when an FMU is missing, damaged, or was built from other sources or sizes."""
    return bool(build_problem(out_dir, config))


def build_problem(out_dir: Path | str = DEFAULT_OUT, config: BuildConfig = BuildConfig()) -> str:
    """Why the FMUs in ``out_dir`` cannot be used for ``config`` ('' when they can): none built, built from
    other sources or sizes, one missing, or one whose bytes are not those the build wrote (truncated,
    overwritten: ``build-info.json`` keeps each FMU's SHA-256)."""
    out = Path(out_dir)
    try:
        info = json.loads((out / "build-info.json").read_text())
    except (OSError, ValueError):
        return "no build here"
    if not isinstance(info, dict):
        return "build-info.json is damaged"
    if info.get("format") != BUILD_FORMAT:
        return "built by another version of tlp-cosim"
    if info.get("source_sha256") != source_hash():
        return "built from other sources"
    if info.get("config") != asdict(config):
        return "built for other sizes"
    hashes = info.get("sha256") or {}
    for spec in available_specs():
        fmu = out / f"{spec.model_identifier}.fmu"
        if not fmu.is_file():
            return f"{fmu.name} is missing"
        if hashes.get(fmu.name) != file_sha256(fmu):
            return f"{fmu.name} is damaged (its SHA-256 is not the one its build recorded)"
    return ""


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


