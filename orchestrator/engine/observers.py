"""Observers of a run (``orchestrator.engine.run_loop``): the time series, the tendon's shape, progress.

The recorders write each row as it comes and flush regularly, so memory
stays flat however long the run, and a run that fails keeps every row it
had computed (libcosim's observer pattern: observers only read).
"""
from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

from orchestrator.engine.outputs import output_row
from orchestrator.engine.run_loop import Observer

__all__ = ["CsvRecorder", "Progress", "TimeSeriesObserver", "ProgressObserver", "TendonShapeObserver",
           "FaceCrossingObserver", "FACE_EVENTS", "face_crossing_warnings"]

FACE_EVENTS = {"top_wet": "hull top under water", "bottom_dry": "hull bottom out of the water"}
"""The hull's face crossings a run records (``system.faces()``), with their words in messages."""


class CsvRecorder:
    def __init__(self, path: Path, columns: list[str], flush_every: int = 200):
        self.path = Path(path)
        self.columns = columns
        self._f = open(self.path, "w", newline="")
        self._w = csv.writer(self._f)
        self._w.writerow(columns)
        self.rows = 0
        self.flush_every = flush_every

    def write(self, values: dict):
        self._w.writerow([f"{values[c]:.10g}" for c in self.columns])
        self.rows += 1
        if self.rows % self.flush_every == 0:
            self._f.flush()

    def close(self):
        if not self._f.closed:
            self._f.flush()
            self._f.close()


class Progress:
    """A progress line on stderr, refreshed at most every ``every`` seconds of wall time."""

    def __init__(self, label: str, duration: float, enabled: bool = True, every: float = 1.0, stream=None):
        self.label, self.duration, self.enabled, self.every = label, duration, enabled, every
        self.stream = stream or sys.stderr
        self.t0 = time.perf_counter()
        self._last = -1e9
        self._tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def update(self, t: float, force: bool = False):
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < self.every:
            return
        self._last = now
        wall = now - self.t0
        rate = t / wall if wall > 0 else 0.0
        # the ETA from the pace since the first report: the first steps may include one-off costs
        # (compiling the kernels on first use) that would make it hours
        ref = getattr(self, "_ref", None)
        if ref is None:
            self._ref = (t, now)
            pace = 0.0
        else:
            pace = (t - ref[0]) / (now - ref[1]) if now > ref[1] and t > ref[0] else rate
        eta = (self.duration - t) / pace if pace > 0 else float("inf")
        eta_text = f"{eta:6.0f} s" if eta != float("inf") else "     ? s"
        msg = (f"[{self.label}] t = {t:8.1f} / {self.duration:.1f} s  {100 * t / self.duration:5.1f} %  "
               f"{rate:7.1f} sim-s/s  ETA {eta_text}")
        self.stream.write(("\r" + msg) if self._tty else (msg + "\n"))
        self.stream.flush()

    def done(self):
        if self.enabled and self._tty:
            self.stream.write("\n")
            self.stream.flush()


class _PeriodicRecorder(Observer):
    """Writes ``_write(system, t)`` to its CSV at the start and every ``every`` steps, closes it at the end."""

    def __init__(self, path: Path, columns: list[str], every: int):
        self.rec = CsvRecorder(path, columns)
        self.every = max(1, int(every))

    def _write(self, system, t):
        raise NotImplementedError

    def started(self, system, t):
        self._write(system, t)

    def step_complete(self, system, n, t):
        if n % self.every == 0:
            self._write(system, t)

    def finished(self, system, t):
        self.rec.close()


class TimeSeriesObserver(_PeriodicRecorder):
    """The output row (``orchestrator.engine.outputs``) every ``every`` steps, and at the start, to a CSV."""

    def __init__(self, path: Path, columns: list[str], every: int, tendon_length: float):
        super().__init__(path, columns, every)
        self.tendon_length = float(tendon_length)
        self.probe = columns[6]

    def _write(self, system, t):
        self.rec.write(output_row(t, system.sample(), self.tendon_length, self.probe))


class ProgressObserver(Observer):
    """The progress line of :class:`Progress`, after each step."""

    def __init__(self, label: str, duration: float, enabled: bool = True):
        self.progress = Progress(label, duration, enabled=enabled)

    def step_complete(self, system, n, t):
        self.progress.update(t)

    def finished(self, system, t):
        self.progress.update(t, force=True)
        self.progress.done()


class TendonShapeObserver(_PeriodicRecorder):
    """Snapshots of the tendon's node positions every ``every`` steps, to a long-format CSV
    (time_s, node, height_m, lateral_m: one row per node and instant). ``shape()`` of the system gives
    (heights [m], lateral displacements [m]) of the nodes, anchor excluded."""

    def __init__(self, path: Path, every: int):
        super().__init__(path, ["time_s", "node", "height_m", "lateral_m"], every)

    def _write(self, system, t):
        x, y = system.shape()
        for i, (nx, ny) in enumerate(zip(x, y), start=1):
            self.rec.write({"time_s": t, "node": i, "height_m": nx, "lateral_m": ny})


class FaceCrossingObserver(Observer):
    """The intervals during which the hull's top face is under water, or its bottom face out of it,
    at the resolution of the macro step: ``system.faces()`` gives (top wet, bottom dry) after each step.
    ``record()`` is what ``run.json`` keeps of them."""

    def __init__(self):
        self.intervals = {k: [] for k in FACE_EVENTS}
        self._open = {}

    def _update(self, system, t):
        for name, on in zip(FACE_EVENTS, system.faces()):
            if on and name not in self._open:
                self._open[name] = t
            elif not on and name in self._open:
                self.intervals[name].append((self._open.pop(name), t))

    def started(self, system, t):
        self._update(system, t)

    def step_complete(self, system, n, t):
        self._update(system, t)

    def finished(self, system, t):
        for name, t0 in self._open.items():
            self.intervals[name].append((t0, t))
        self._open = {}

    def record(self) -> dict:
        """{event: {count, total_s, first_s, intervals_s}} [s]: each interval from the first step's end
        at which the face was across the surface to the first at which it no longer was (or the run's
        end)."""
        out = {}
        for name, iv in self.intervals.items():
            out[name] = {"count": len(iv), "total_s": float(sum(b - a for a, b in iv)),
                         "first_s": float(iv[0][0]) if iv else None,
                         "intervals_s": [[float(a), float(b)] for a, b in iv]}
        return out


def face_crossing_warnings(record: dict) -> list[str]:
    """One sentence per face that crossed the surface: "hull top under water 12 times, 41 s in all,
    first at 38.9 s"."""
    out = []
    for name, r in (record or {}).items():
        if r and r.get("count"):
            n = r["count"]
            out.append(f"{FACE_EVENTS[name]} {n} time{'s' if n != 1 else ''}, {r['total_s']:.4g} s in all, "
                       f"first at {r['first_s']:g} s")
    return out
