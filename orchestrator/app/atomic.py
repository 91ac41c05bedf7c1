"""Files written whole or not at all, through a private temporary file: no reader sees a torn file, and
no fixed name is followed (a symlink planted at ``.results.nc.tmp`` is never written through)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write", "write_text", "write_csv", "umask_mode", "save_figure"]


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
