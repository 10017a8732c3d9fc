"""Progress of running scenes, read from their JSON progress lines: bars or plain lines.

A scene's script prints JSON events (``progress``, ``warning``, ``done``) that go into its
folder's ``log.jsonl``.  One scene run in this process draws its own bar (:func:`_slot` keeps
the bars of concurrent scenes apart); a sweep draws one bar for itself and one per running scene
from the scenes' logs (:class:`SweepProgress`), which works the same for remote workers on a
shared filesystem.  Off a terminal (``nohup``, a batch job) a plain progress line is logged
every ``PROGRESS_LINE_S`` seconds instead.

Cost: a sweep reads only what each running scene's log gained, once every ``poll_s`` seconds.
"""
from __future__ import annotations

import json
import logging
import sys
import threading
import time
from pathlib import Path

_LOG = logging.getLogger(__name__)
#: Seconds between two plain progress lines off a terminal (a sweep's, or one scene's).
PROGRESS_LINE_S = 60.0


def _duration(seconds: float) -> str:
    """``"1 h 05 min"``, ``"12 min"``, ``"40 s"``."""
    seconds = max(0.0, float(seconds))
    if seconds >= 3600:
        return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def _scene_line(name: str, ev: dict) -> str:
    """A plain progress line from a scene's JSON progress event (fraction, t~, rate, ETA)."""
    parts = [f"{name}: {100 * min(1.0, ev['iter'] / ev['n_total']):.0f} % "
             f"({ev['iter']}/{ev['n_total']} steps)"]
    if "t_tilde" in ev:
        parts.append(f"t~ {ev['t_tilde']:.2f}" + (f"/{ev['duration_t_tilde']:g}"
                                                  if "duration_t_tilde" in ev else ""))
    if ev.get("steps_per_s"):
        parts.append(f"{ev['steps_per_s']:.0f} steps/s")
        eta = ev.get("eta_s", (ev["n_total"] - ev["iter"]) / ev["steps_per_s"])
        parts.append(f"ETA {_duration(eta)}")
    return ", ".join(parts)


_bar_lock = threading.Lock()
_bar_slots = [False, False, False, False]


def _slot():
    with _bar_lock:
        for i, used in enumerate(_bar_slots):
            if not used:
                _bar_slots[i] = True
                return i
        return 0


def _free(i):
    with _bar_lock:
        _bar_slots[i] = False


class _Tail:
    """Reads a job's ``log.jsonl`` from where it stood at submission, for its progress."""

    def __init__(self, path: Path):
        self.path = Path(path)
        try:
            self.offset = self.path.stat().st_size
        except OSError:
            self.offset = 0
        self.partial = ""
        self.started = False
        self.fraction = 0.0
        #: the fraction it stood at when this sweep first read it (a resumed run's checkpoint)
        self.baseline: float | None = None
        self.resumed = False
        self.last: dict = {}  # the last progress event (t~, steps/s, ETA)
        self.warnings: list[str] = []  # the script's warnings not yet logged

    def poll(self) -> None:
        try:
            with open(self.path) as fh:
                fh.seek(self.offset)
                chunk = fh.read()
                self.offset = fh.tell()
        except OSError:
            return
        lines = (self.partial + chunk).split("\n")
        self.partial = lines.pop()
        for line in lines:
            try:
                ev = json.loads(line)
            except ValueError:
                continue
            self.started = True
            kind = ev.get("event")
            if ev.get("n_total") and "iter" in ev:
                self.fraction = min(1.0, max(0.0, ev["iter"] / ev["n_total"]))
            if kind == "start":
                self.resumed = bool(ev.get("resumed"))
                self.baseline = self.fraction if self.resumed else 0.0
            elif self.baseline is None:  # its start was logged before this sweep looked
                self.baseline = self.fraction
            if kind == "progress" and ev.get("n_total"):
                self.last = ev
            if kind == "warning":
                self.warnings.append(str(ev.get("message", ev)))
            if kind == "done":
                self.fraction = 1.0

    @property
    def gained(self) -> float:
        """The fraction this sweep has run of it (not what a checkpoint brought)."""
        return self.fraction - (self.baseline or 0.0)


class SweepProgress:
    """The sweep's progress, with ETA, from the jobs' logs: bars on a terminal, lines elsewhere.

    The host reads each submitted job's ``log.jsonl`` in its cache folder (the YADE script's
    JSON progress lines), so this works the same whether the job runs in a local process or
    on a Dask worker that writes to the shared data folder.  When ``file`` (default stderr) is
    a terminal, one bar for the sweep and one per running job: a job's bar appears when its log
    grows (the job started, not merely queued) and closes when it finishes.  Otherwise (a
    ``nohup`` run, a batch job, CI) nothing is drawn on ``file``; every ``line_s`` seconds one
    plain line goes to ``log`` instead, e.g.::

        sweep: 1.43/6 jobs (24 %), 0.52 jobs/h, ETA 8 h 47 min; walking small 31 % t~ 4.97/16

    (jobs done counting the running ones' fractions; the rate is of the work this sweep has
    done since it started, so a run resumed from a checkpoint does not count what it resumed
    at), and a job's warnings are logged as they appear in its log.  Once every job has
    started and each logs its own ETA (a run's ``eta_s``), the sweep's ETA is the slowest
    one's: a rate in jobs per hour would count a bed of minutes as much as a run of hours.

    Parameters
    ----------
    total : int
        Jobs in the sweep that are not reused.
    enabled : bool
        ``False`` shows nothing and reads no logs.
    file : file-like, optional
        Where bars are drawn (default ``sys.stderr``).
    log : callable, optional
        Receives the plain lines (default: INFO records of this module's logger).
    """

    #: Seconds between two reads of the logs while jobs run.
    poll_s = 1.0
    #: Seconds between two plain progress lines (off a terminal).
    line_s = PROGRESS_LINE_S

    def __init__(self, total: int, enabled: bool = True, file=None, log=None):
        self.file = sys.stderr if file is None else file
        self.enabled = bool(enabled)
        self.bars_on = self.enabled and bool(getattr(self.file, "isatty", lambda: False)())
        self.log = _LOG.info if log is None else log
        self.total = total
        self.jobs: dict[str, tuple[str, _Tail]] = {}
        self.bars: dict[str, object] = {}
        self.slots: dict[str, int] = {}
        self.finished = 0
        self.gained_finished = 0.0  # of the finished jobs, what this sweep ran of them
        self.sweep = None
        self.started = self.last_line = time.monotonic()
        if self.bars_on:
            from tqdm import tqdm

            self._tqdm = tqdm
            self.sweep = tqdm(total=total, desc="sweep", unit="job", position=0, file=self.file,
                              dynamic_ncols=True,
                              bar_format="{desc}: {n:.2f}/{total} jobs |{bar}| "
                                         "{elapsed}<{remaining}")

    def _position(self) -> int:
        used = set(self.slots.values())
        return next(i for i in range(1, len(used) + 2) if i not in used)

    def start(self, key: str, scene) -> None:
        """Watch a job just submitted (a ``Scene``: its name and folder)."""
        if self.enabled:
            self.jobs[key] = (scene.name, _Tail(Path(scene.folder) / "log.jsonl"))

    def done(self) -> float:
        """Jobs done, counting each running job's fraction."""
        return self.finished + sum(t.fraction for _, t in self.jobs.values())

    def line(self, now: float | None = None) -> str:
        """The plain progress line: done/total, fraction, rate, ETA, each running job's t~."""
        now = time.monotonic() if now is None else now
        done = self.done()
        head = f"sweep: {done:.2f}/{self.total} jobs ({100 * done / max(self.total, 1):.0f} %)"
        gained = self.gained_finished + sum(t.gained for _, t in self.jobs.values())
        rate = gained / max(now - self.started, 1e-9)
        own = [t.last.get("eta_s") for _, t in self.jobs.values()]
        if self.finished + len(own) == self.total and own and None not in own:
            # nothing left to start: the sweep ends with its slowest job, whatever its cost
            head += f", ETA {_duration(max(own))} (the slowest running job's)"
        elif gained > 0:
            head += (f", {3600 * rate:.2g} jobs/h, "
                     f"ETA {_duration((self.total - done) / rate)}")
        running = []
        for name, tail in self.jobs.values():
            if tail.started:
                job = f"{name} {100 * tail.fraction:.0f} %"
                if "t_tilde" in tail.last:
                    job += f" t~ {tail.last['t_tilde']:.2f}" + (
                        f"/{tail.last['duration_t_tilde']:g}" if "duration_t_tilde" in tail.last
                        else "")
                running.append(job)
        return head + ("; " + ", ".join(running) if running else "")

    def update(self) -> None:
        """Read what the running jobs logged and redraw (or, off a terminal, log a line)."""
        if not self.enabled:
            return
        if not self.bars_on:
            for name, tail in self.jobs.values():
                tail.poll()
                for warning in tail.warnings:
                    self.log(f"{name}: warning: {warning}")
                tail.warnings.clear()
            now = time.monotonic()
            if now - self.last_line >= self.line_s:
                self.last_line = now
                self.log(self.line(now))
            return
        for key, (name, tail) in self.jobs.items():
            tail.poll()
            bar = self.bars.get(key)
            if bar is None and tail.started:
                self.slots[key] = self._position()
                bar = self.bars[key] = self._tqdm(
                    total=1.0, initial=tail.fraction, desc=name + (" (resumed)" if tail.resumed
                                                                   else ""),
                    position=self.slots[key], file=self.file, leave=False, dynamic_ncols=True,
                    bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}")
            if bar is not None:
                bar.n = tail.fraction
                bar.refresh()
        self.sweep.n = self.done()
        self.sweep.refresh()

    def finish(self, key: str) -> None:
        """A job ended (finished or failed): drop its bar, count it."""
        if not self.enabled:
            return
        _, tail = self.jobs.pop(key, (None, None))
        if tail is not None:
            self.gained_finished += 1.0 - (tail.baseline or 0.0)
        self.slots.pop(key, None)
        bar = self.bars.pop(key, None)
        if bar is not None:
            bar.close()
        self.finished += 1
        self.update()

    def close(self) -> None:
        """Close every bar."""
        for bar in self.bars.values():
            bar.close()
        self.bars.clear()
        self.slots.clear()
        if self.sweep is not None:
            self.sweep.close()
