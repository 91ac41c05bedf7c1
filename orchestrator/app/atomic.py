"""Files written whole or not at all, through a private temporary file: no reader sees a torn file, and
no fixed name is followed (a symlink planted at ``.results.nc.tmp`` is never written through)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write", "write_text", "write_csv", "write_json", "json_text", "read_json_row", "umask_mode",
           "save_figure"]


def umask_mode(mode: int = 0o666) -> int:
    """``mode`` less this process's umask: the mode an ordinary ``open`` would give a new file."""
    mask = os.umask(0)
    os.umask(mask)
    return mode & ~mask


def atomic_write(path: Path, write) -> Path:
    """Call ``write(tmp)`` on a new private file beside ``path`` (made with O_EXCL by ``mkstemp``, under a
    name nobody can predict), give it the umask's mode, and rename it onto ``path``; the temporary file
    is removed if anything fails. Returns ``path``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, umask_mode())
        os.replace(tmp, path)
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)
    return path


def write_text(path: Path, text: str) -> Path:
    """``text`` into ``path`` through :func:`atomic_write`."""
    return atomic_write(path, lambda tmp: tmp.write_text(text))


def write_csv(path: Path, rows: list[dict], columns=None) -> Path:
    """``rows`` (dicts) as CSV with a header of ``columns`` (default: the first row's keys; keys beyond them
    are left out) through :func:`atomic_write`; no rows and no columns give an empty file."""
    import csv
    columns = columns or (list(rows[0]) if rows else [])

    def write(tmp):
        with open(tmp, "w", newline="") as f:
            if columns:
                w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
                w.writeheader()
                w.writerows(rows)
    return atomic_write(path, write)


def save_figure(fig, path: Path, **kwargs) -> Path:
    """``fig.savefig`` through :func:`atomic_write` (the format from ``path``'s suffix, since the temporary
    name has none of its own)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fmt = path.suffix.lstrip(".").lower() or "png"
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, **kwargs))


def _strict(o):
    """``o`` with numpy values made Python ones and every NaN or infinity made None: JSON has no such
    numbers, and strict readers (JavaScript's JSON.parse, jq, Go, serde) refuse Python's NaN."""
    import math

    import numpy as np
    if isinstance(o, dict):
        return {str(k): _strict(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_strict(v) for v in o]
    if isinstance(o, np.ndarray):
        return _strict(o.tolist())
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def json_text(obj, indent: int | None = 1) -> str:
    """``obj`` as strict JSON (RFC 8259): NaN and infinities written as null, numpy values as numbers."""
    import json
    return json.dumps(_strict(obj), indent=indent, allow_nan=False)


def write_json(path: Path, obj, indent: int | None = 1) -> Path:
    """``obj`` as strict JSON (:func:`json_text`) into ``path`` through :func:`atomic_write`."""
    return write_text(path, json_text(obj, indent))


def read_json_row(text: str) -> dict:
    """A summary row written by :func:`write_json`: its top-level nulls read back as NaN (a statistic
    that could not be computed), so that the row's numbers stay numbers."""
    import json
    import math
    row = json.loads(text)
    return {k: (math.nan if v is None else v) for k, v in row.items()} if isinstance(row, dict) else row
