"""Compiled kernels: numba's ``njit`` with a compile cache keyed on the source and shared by every copy of it.

Why not numba's own ``cache=True``: it puts the cache beside the source file
(or under ``NUMBA_CACHE_DIR`` in a folder named after the file's path), and
every FMU importer extracts an FMU into a new temporary folder, so each run
would compile again. Here the cache lives in one folder per user,

    $TLP_COSIM_CACHE_DIR, else $XDG_CACHE_HOME/tlp-cosim, else ~/.cache/tlp-cosim,

under ``numba/<hash>``, the hash being that of every ``.py`` file of the
package that holds the kernels (``fmus`` in a checkout, its renamed copy
inside an FMU). Any change to any of those files gives a new hash, so a
stale cache never runs, even where a kernel calls one in another file
(numba's own stamp is per file and misses that). Where the folder cannot be
written, kernels are compiled at every start (slower, still correct) and
``CACHE_STATUS`` says why. A damaged entry (a truncated index or data file)
is removed and compiled again, and an entry that cannot be stored (a full
disk) leaves the kernel compiled for the process: each with a warning and
a line in ``HEALED``, never a failed run.

Setting ``TLP_COSIM_NO_JIT=1`` runs the kernels as plain Python (numba's
``NUMBA_DISABLE_JIT``), for debugging; it is slow.
"""
from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numba
from numba.core import caching

__all__ = ["kernel", "SOURCE_HASH", "CACHE_DIR", "CACHE_STATUS", "HEALED", "cache_root"]

_PKG_ROOT = Path(__file__).resolve().parent.parent


def _package_hash() -> str:
    h = hashlib.sha256()
    for f in sorted(_PKG_ROOT.rglob("*.py")):
        h.update(f.relative_to(_PKG_ROOT).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:24]


def cache_root() -> Path:
    """The folder of this user's tlp-cosim caches."""
    env = os.environ.get("TLP_COSIM_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "tlp-cosim"


SOURCE_HASH = _package_hash()
CACHE_DIR = cache_root() / "numba" / f"{numba.__version__}-{SOURCE_HASH}"


def _writable(path: Path) -> str:
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError as exc:
        return f"not cached: {path} is not writable ({exc.strerror or exc})"
    return "cached"


CACHE_STATUS = _writable(CACHE_DIR)


class _SharedLocator(caching._CacheLocator):
    """Numba cache locator: one folder per source hash, whatever the path of the source file."""

    def __init__(self, py_func, py_file):
        self._lineno = py_func.__code__.co_firstlineno
        self._path = str(CACHE_DIR / Path(py_file).stem)

    def get_cache_path(self):
        return self._path

    def get_source_stamp(self):
        return SOURCE_HASH

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            Path(py_file).resolve().relative_to(_PKG_ROOT)
        except (ValueError, OSError):
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


if _SharedLocator not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes.insert(0, _SharedLocator)

HEALED: list[str] = []
"""What this process found wrong with the cache and worked round, one line each (also warned)."""


def _ours(cache) -> bool:
    return isinstance(getattr(getattr(cache, "_impl", None), "locator", None), _SharedLocator)


def _heal(cache, what: str, exc: BaseException) -> None:
    import warnings
    line = (f"the compiled-kernel cache {cache._cache_path} {what} ({type(exc).__name__}: "
            f"{' '.join(str(exc).split())[:120]})")
    HEALED.append(line)
    warnings.warn(line, RuntimeWarning, stacklevel=3)


_numba_load = caching.Cache.load_overload
_numba_save = caching.Cache.save_overload


def _load_or_heal(self, sig, target_context):
    """numba's load, but a damaged entry of our cache (a truncated or overwritten index or data file:
    numba raises UnpicklingError, EOFError, UnicodeDecodeError...) is removed and compiled again,
    once, with a warning, instead of failing every later run."""
    try:
        return _numba_load(self, sig, target_context)
    except Exception as exc:  # noqa: BLE001 - whatever the damaged file makes pickle raise
        if not _ours(self):
            raise
        cf = self._cache_file
        stem = Path(cf._index_path).name.rsplit(".", 1)[0]
        for f in Path(self._cache_path).glob(stem + ".*"):
            try:
                f.unlink()
            except OSError:
                pass
        _heal(self, "was damaged: its files for this kernel were removed and it is compiled again", exc)
        return None


def _save_or_go_on(self, sig, data):
    """numba's save, but a cache that cannot take the entry (a full disk, a folder made read-only) leaves
    the kernel compiled for this process, with a warning, instead of failing the run."""
    try:
        return _numba_save(self, sig, data)
    except OSError as exc:
        if not _ours(self):
            raise
        _heal(self, "could not store a compiled kernel: it is compiled again in every process", exc)


caching.Cache.load_overload = _load_or_heal
caching.Cache.save_overload = _save_or_go_on

_CACHE = CACHE_STATUS == "cached"

if os.environ.get("TLP_COSIM_NO_JIT") == "1":
    numba.config.DISABLE_JIT = True


def kernel(fn=None, **options):
    """``numba.njit`` with the shared cache (where it can be written); use as ``@kernel``."""
    options.setdefault("cache", _CACHE)
    options.setdefault("nogil", True)
    if fn is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(fn)
