"""The exports (``export-ssp``, ``export-osp``) as commands: their FMUs checked against the scenario, and
their files written the way every command of this tool writes (docs/reliability.md).

``orchestrator.export.ssp`` makes the files; here they are made in a private place and moved in whole,
so that no reader sees a half-written file and no symlink planted at an output's name is followed,
and a user's own file of the same name is never replaced: an SSP file is replaced only if this tool
wrote it (its SSD's ``generationTool``), an OSP folder's files only where its manifest lists them.
"""
from __future__ import annotations

import os
import tempfile
import zipfile
from pathlib import Path

from orchestrator.app.atomic import atomic_write, umask_mode
from orchestrator.app.ownership import check_owned, write_manifest
from orchestrator.app.runner import OutDirError, check_fmus
from orchestrator.engine.system import fmu_paths

__all__ = ["export_ssp", "export_osp", "SSP_MARK", "OSP_STRUCTURE"]

SSP_MARK = b'generationTool="tlp-cosim export-ssp"'
"""What marks an SSP file as this tool's (its SSD's generationTool): a new export may replace it."""
OSP_STRUCTURE = "OspSystemStructure.xml"


def _checked_fmus(sc, fmu_dir) -> dict:
    paths = fmu_paths(fmu_dir, sc["tendon"]["model"])
    check_fmus(paths, sc)       # a 10-node FMU is never exported under a 50-node scenario's name
    return paths


def export_ssp(sc, out, fmu_dir, **options) -> Path:
    """:func:`orchestrator.export.ssp.export_ssp` into ``out``, replacing only an SSP this tool wrote."""
    from orchestrator.export import ssp
    out = Path(out)
    _check_ssp_target(out)
    _checked_fmus(sc, fmu_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(out, lambda tmp: ssp.export_ssp(sc, tmp, fmu_dir, **options))


def _check_ssp_target(out: Path) -> None:
    if not (out.exists() or out.is_symlink()):
        return
    if out.is_dir():
        raise OutDirError(f"--out {out}: a folder; give the SSP file's name (for example {out / 'case1.ssp'})")
    try:
        with zipfile.ZipFile(out) as z:
            ours = SSP_MARK in z.read("SystemStructure.ssd")
    except (OSError, KeyError, zipfile.BadZipFile):
        ours = False
    if not ours or out.is_symlink():
        raise OutDirError(f"--out {out}: exists and this tool did not write it (not an SSP of tlp-cosim export-ssp): "
                          "move it away or give another name (nothing was changed)")


def export_osp(sc, out_dir, fmu_dir, **options) -> Path:
    """:func:`orchestrator.export.ssp.export_osp` into folder ``out_dir``: written in a private folder beside
    it and moved in file by file; refused where a file of its names is not one an export wrote."""
    from orchestrator.export import ssp
    out_dir = Path(out_dir)
    paths = _checked_fmus(sc, fmu_dir)
    if any(os.path.realpath(out_dir) == os.path.realpath(p.parent) for p in paths.values()):
        raise OutDirError(f"--out {out_dir}: the folder of the FMUs it would copy (--fmu-dir): give another folder")
    writes = [OSP_STRUCTURE, *(p.name for p in paths.values())]
    check_owned(out_dir, "export-osp", writes=writes, adopt=_earlier_osp_export)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{out_dir.name}.export-", dir=out_dir.parent) as tmp:
        ssp.export_osp(sc, Path(tmp), fmu_dir, **options)
        out_dir.mkdir(exist_ok=True)
        write_manifest(out_dir, "export-osp", writes)
        for f in sorted(Path(tmp).iterdir(), key=lambda f: f.name == OSP_STRUCTURE):   # the structure last
            os.chmod(f, umask_mode())
            os.replace(f, out_dir / f.name)          # a symlink at the name is replaced, never followed
    return out_dir / OSP_STRUCTURE


def _earlier_osp_export(folder: Path) -> dict | None:
    """The manifest of an OSP export written before manifests were kept: its structure names our three
    simulators and the hull's FMU."""
    xml = folder / OSP_STRUCTURE
    try:
        text = xml.read_text() if xml.is_file() and not xml.is_symlink() else ""
    except (OSError, UnicodeDecodeError):
        return None
    if not all(f'name="{c}"' in text for c in ("waves", "hull", "tendon")) or 'source="TlpHull.fmu"' not in text:
        return None
    return {"tool": "tlp-cosim", "kind": "export-osp", "legacy": True, "identity": "",
            "files": [OSP_STRUCTURE, "TlpWaves.fmu", "TlpHull.fmu", "TlpTendonBeam.fmu", "TlpTendonSpring.fmu"]}
