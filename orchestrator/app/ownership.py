"""Result folders owned by the commands that wrote them, one writer at a time.

* **A manifest** (``.tlp-cosim-manifest.json``) lists the files a command wrote into a folder, with the
  command's kind (``run``, ``ensemble``, ``reproduce``) and the identity of what it ran. A later command
  replaces only those files; anything else in the folder is the user's, and a command that would write
  over it refuses, naming it.
* **A lock** (``.<folder>.tlp-cosim.lock`` beside the folder, made with ``O_CREAT | O_EXCL``, so that a
  planted file or symlink is never written through) lets one command write a folder at a time. A
  second is refused with the holder's process id, host and command; a lock whose process is gone (same
  host) is stale and taken over, with a note.
* **Publishing**: a run writes into a private folder made by ``mkdtemp`` beside its result folder, and
  its files are renamed into place only when it completes or stops. Each rename is atomic, so no reader
  sees a torn file; ``run.json``, which says what the folder holds, goes first out and last in.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import socket
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["MANIFEST", "FolderBusyError", "FolderLock", "read_manifest", "write_manifest", "add_to_manifest",
           "check_owned",
           "legacy_manifest", "claimed",
           "publish", "private_folder", "remove_stale_partials", "deferred_interrupt"]

MANIFEST = ".tlp-cosim-manifest.json"
_LOCK_SUFFIX = ".tlp-cosim.lock"
_PARTIAL = ".partial-"


def _json_object(path: Path) -> dict | None:
    """The JSON object in ``path``, or None (absent, a symlink, unreadable, or not an object)."""
    if path.is_symlink() or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


class FolderBusyError(OSError):
    """Another command is writing the folder: one line naming its process."""


def _lock_path(folder: Path) -> Path:
    folder = Path(os.path.abspath(folder))
    return folder.parent / f".{folder.name}{_LOCK_SUFFIX}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class FolderLock:
    """``with FolderLock(folder, "run case1"):`` holds the folder's lock, or raises
    :class:`FolderBusyError` naming the process that holds it."""

    def __init__(self, folder, command: str = ""):
        self.folder = Path(folder)
        self.path = _lock_path(self.folder)
        self.command = command or " ".join(Path(a).name if i == 0 else a for i, a in enumerate(sys.argv))[:200]
        self.held = False
        self.notes: list[str] = []

    def _holder(self) -> dict:
        return _json_object(self.path) or {}

    def acquire(self) -> "FolderLock":
        try:
            return self._acquire()
        except FolderBusyError:
            raise
        except OSError as exc:
            from orchestrator.app.runner import OutDirError
            raise OutDirError(f"result folder {self.folder}: cannot be written: {exc.strerror or exc}") from None

    def _acquire(self) -> "FolderLock":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        me = {"pid": os.getpid(), "host": socket.gethostname(), "command": self.command,
              "since": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        for attempt in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY | getattr(os, "O_NOFOLLOW", 0), 0o644)
            except FileExistsError:
                h = self._holder()
                pid = h.get("pid")
                stale = (attempt == 0 and h.get("host") == me["host"] and isinstance(pid, int) and not _alive(pid))
                if stale:
                    self.notes.append(f"took over the stale lock of process {pid} ({h.get('command', '?')}), "
                                      f"which no longer runs")
                    os.unlink(self.path)
                    continue
                if not h and attempt == 0:
                    # being written this instant by its holder, or left empty by a crash: look again
                    time.sleep(0.2)
                    h = self._holder()
                    if not h:
                        self.notes.append(f"took over an empty lock {self.path.name}")
                        os.unlink(self.path)
                        continue
                raise FolderBusyError(
                    f"result folder {self.folder}: in use by process {h.get('pid', '?')} on {h.get('host', '?')} "
                    f"({h.get('command', '?')}, since {h.get('since', '?')}): wait for it to finish, or give another "
                    f"--out (its lock: {self.path})") from None
            with os.fdopen(fd, "w") as f:
                json.dump(me, f)
            self.held = True
            return self
        raise FolderBusyError(f"result folder {self.folder}: its lock {self.path} could not be taken")

    def release(self) -> None:
        if self.held:
            if self._holder().get("pid") == os.getpid():
                try:
                    os.unlink(self.path)
                except FileNotFoundError:
                    pass
            self.held = False

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
        return False


class deferred_interrupt:
    """``with deferred_interrupt():`` holds a Ctrl-C (SIGINT) back until the block ends, then raises it:
    moving a stopped run's files into place is not cut in the middle (main thread only; elsewhere a
    no-op)."""

    def __enter__(self):
        import signal
        import threading
        self.got, self.old = False, None
        if threading.current_thread() is threading.main_thread():
            self.old = signal.getsignal(signal.SIGINT)

            def hold(signum, frame):
                self.got = True
            signal.signal(signal.SIGINT, hold)
        return self

    def __exit__(self, exc_type, exc, tb):
        import signal
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)
        if self.got and exc_type is None:
            raise KeyboardInterrupt
        return False


def read_manifest(folder) -> dict | None:
    """The folder's manifest, or None (none, or not one of ours)."""
    data = _json_object(Path(folder) / MANIFEST)
    return data if data is not None and isinstance(data.get("files"), list) else None


def write_manifest(folder, kind: str, files, identity: str = "", **extra) -> None:
    """Record that ``kind`` wrote ``files`` (names relative to ``folder``) for ``identity``."""
    from orchestrator.app.atomic import write_text
    data = {"tool": "tlp-cosim", "kind": kind, "identity": identity, "files": sorted(set(files)),
            "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **extra}
    write_text(Path(folder) / MANIFEST, json.dumps(data, indent=1))


def add_to_manifest(folder, names) -> None:
    """List ``names`` among the files of ``folder``'s manifest (a figure drawn later by ``plot``), keeping
    the rest of it; nothing for a folder without one."""
    from orchestrator.app.atomic import write_text
    man = read_manifest(folder)
    if man is not None and not set(names) <= set(man["files"]):
        man["files"] = sorted(set(man["files"]) | set(names))
        write_text(Path(folder) / MANIFEST, json.dumps(man, indent=1))


def _entries(folder: Path) -> list[str]:
    """The folder's visible entries (hidden names are the tool's own bookkeeping, or the user's dotfiles,
    which no command writes)."""
    return sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))


def legacy_manifest(folder, marker: str, keys, kind: str, files, identity=None) -> dict | None:
    """The manifest of a folder this tool wrote before it kept manifests: ``marker`` (a JSON file) holds
    all of ``keys``, as only this tool's own writes it; its owned ``files`` are those of ``kind``.
    ``identity`` (a function of the marker's data) gives what it ran. None if the folder is not such."""
    data = _json_object(Path(folder) / marker)
    if data is None or not all(k in data for k in keys):
        return None
    return {"tool": "tlp-cosim", "kind": kind, "files": list(files), "legacy": True,
            "identity": identity(data) if identity else ""}


def check_owned(folder, kind: str, writes=(), identity: str | None = None, overwrite: bool = False,
                same_identity_ok: bool = True, adopt=None) -> dict | None:
    """Refuse (:class:`~orchestrator.app.runner.OutDirError`) a folder a ``kind`` command may not write:

    * entries this tool did not write (no manifest lists them): named, whatever ``overwrite`` says, if
      they are in the way (their names among ``writes``, or any entry when no manifest exists), since the
      command would replace or mix with them;
    * a manifest of another kind of command;
    * a manifest of the same kind for another ``identity`` (other settings), unless ``overwrite``.

    ``adopt(folder)`` may give the manifest of a folder an earlier version wrote (:func:`legacy_manifest`).
    Returns the manifest (None for a new or empty folder)."""
    from orchestrator.app.runner import OutDirError
    folder = Path(folder)
    if not folder.exists() and not folder.is_symlink():
        return None
    if not folder.is_dir():
        raise OutDirError(f"result folder {folder}: cannot be written: it is a file")
    present = _entries(folder)
    man = read_manifest(folder)
    if man is None and adopt is not None:
        man = adopt(folder)          # written by an earlier version, before manifests: still the tool's
    if man is None:
        if present:
            raise OutDirError(f"result folder {folder}: holds {_names(present)}, which this tool did not write: "
                              f"give an empty or new folder, or move them away (nothing was changed)")
        return None
    owned = set(man["files"])
    foreign = [n for n in present if n not in owned]
    in_way = [n for n in foreign if n in set(writes)]
    if in_way:
        raise OutDirError(f"result folder {folder}: {_names(in_way)} would be replaced but this tool did not "
                          f"write it: move it away or give another folder (nothing was changed)")
    if man.get("kind") != kind:
        raise OutDirError(f"result folder {folder}: holds the results of '{man.get('kind')}', not of '{kind}': give "
                          f"another folder (nothing was changed)")
    if identity is not None and man.get("identity") != identity and not overwrite:
        raise OutDirError(f"result folder {folder}: holds the results of another {kind} (other settings: "
                          f"{man.get('describe') or man.get('identity', '?')[:12]}): give another folder, or "
                          f"--overwrite (overwrite=True) to replace the files it lists (nothing was changed)")
    if identity is not None and man.get("identity") == identity and not same_identity_ok and not overwrite:
        raise OutDirError(f"result folder {folder}: already holds these results: --overwrite to write them again")
    return man


def _names(names) -> str:
    names = list(names)
    shown = ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")
    return shown


@contextlib.contextmanager
def claimed(folder, kind: str, files, command: str, log, adopt=None, describe: str = ""):
    """``with claimed(out, "ensemble", FILES, ...):`` holds ``folder``'s lock, checks that the folder is new,
    empty or a ``kind``'s (:func:`check_owned`), and writes its manifest at once, so that an interrupted
    command's folder is still its own on a rerun. ``log`` receives the lock's notes."""
    with FolderLock(folder, command) as lock:
        for note in lock.notes:
            log(f"{kind}: note: {note}")
        check_owned(folder, kind, writes=files, adopt=adopt)
        Path(folder).mkdir(parents=True, exist_ok=True)
        write_manifest(folder, kind, files, describe=describe)
        yield lock


def private_folder(folder) -> Path:
    """A new private folder beside ``folder`` (``mkdtemp``: a name nobody can predict or plant)."""
    folder = Path(os.path.abspath(folder))
    folder.parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=f".{folder.name}{_PARTIAL}", dir=folder.parent))


def remove_stale_partials(folder) -> list[Path]:
    """Remove the private folders an interrupted command left beside ``folder`` (call with its lock held:
    no other command is then writing one)."""
    folder = Path(os.path.abspath(folder))
    gone = []
    if folder.parent.is_dir():
        for p in folder.parent.glob(f".{folder.name}{_PARTIAL}*"):
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)
                gone.append(p)
    return gone


def publish(tmp, folder, kind: str, identity: str, previous: dict | None = None, **extra) -> list[str]:
    """Move the files of the private folder ``tmp`` into ``folder``: the old manifest's files that the new
    run does not write are removed, ``run.json`` is removed first and put back last (a reader sees a
    complete old folder, a folder without ``run.json``, or the complete new one), each file by an atomic
    rename, and the manifest is written. ``previous`` is the manifest :func:`check_owned` returned, for a
    folder an earlier version wrote without one. Returns the names published."""
    tmp, folder = Path(tmp), Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    old = read_manifest(folder) or previous       # ``previous``: what check_owned found (an adopted folder)
    new = sorted(p.name for p in tmp.iterdir() if not p.name.startswith("."))
    marker = "run.json"
    if (folder / marker).exists() and old is not None and marker in old["files"]:
        (folder / marker).unlink()
    for name in [n for n in new if n != marker] + ([marker] if marker in new else []):
        src, dst = tmp / name, folder / name
        if dst.is_dir() and not dst.is_symlink():
            shutil.rmtree(dst)
        os.replace(src, dst)
    if old is not None:
        for name in set(old["files"]) - set(new):
            p = folder / name
            if p.is_symlink() or p.is_file():
                p.unlink()
            elif p.is_dir():
                shutil.rmtree(p)
    write_manifest(folder, kind, new, identity, **extra)
    shutil.rmtree(tmp, ignore_errors=True)
    return new
