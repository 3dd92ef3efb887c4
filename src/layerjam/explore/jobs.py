"""Solves in background threads, one per channel of the page (main, sweep, check, export): a new job on a
channel cancels the one before it; a job reports its progress and stops at its next report once cancelled."""

from __future__ import annotations

import itertools
import threading
import time
import traceback
from collections.abc import Callable

#: solves running at once (the others wait): the page's channels share the machine's cores
RUNNING_AT_ONCE = 2
#: finished jobs kept for the page to collect
KEPT = 64
#: seconds `Jobs.cancel_all` waits for the cancelled jobs to stop
STOP_WAIT = 5.0


class Cancelled(Exception):
    """Raised inside a job by its progress report once it is cancelled."""


class Job:
    """One background computation: `state` is running, done, error or cancelled; `fraction` 0 … 1."""

    def __init__(self, number: int, channel: str):
        self.id, self.channel = str(number), channel
        self.state, self.fraction, self.message = "running", 0.0, "waiting"
        self.payload, self.error = None, None
        self.cancel_event = threading.Event()
        self.started = time.perf_counter()
        self.finished = threading.Event()

    def report(self, fraction: float, message: str = "") -> None:
        """Record progress; raises Cancelled once the job is cancelled (so the solver stops there)."""
        if self.cancel_event.is_set():
            raise Cancelled()
        self.fraction, self.message = max(0.0, min(1.0, fraction)), message

    def cancel(self) -> None:
        self.cancel_event.set()

    def status(self) -> dict:
        """JSON-ready state; the payload or the error once finished."""
        out = {"job": self.id, "channel": self.channel, "state": self.state, "fraction": self.fraction,
               "message": self.message, "elapsed_s": time.perf_counter() - self.started}
        if self.state == "done":
            out["payload"] = self.payload
        elif self.state == "error":
            out["error"] = self.error
        return out


class Jobs:
    """The jobs of one server."""

    def __init__(self, error: Callable[[BaseException], dict]):
        self.error = error  # exception -> JSON-ready error
        self.jobs: dict[str, Job] = {}
        self.latest: dict[str, Job] = {}
        self.lock = threading.Lock()
        self.slots = threading.Semaphore(RUNNING_AT_ONCE)
        self.numbers = itertools.count(1)

    def submit(self, channel: str, work: Callable[[Job], dict]) -> Job:
        """Run `work(job)` (returning the payload) in a daemon thread, cancelling the channel's previous job."""
        with self.lock:
            job = Job(next(self.numbers), channel)
            previous = self.latest.get(channel)
            if previous is not None:
                previous.cancel()
            self.latest[channel] = job
            self.jobs[job.id] = job
            for old in list(self.jobs)[:-KEPT]:
                del self.jobs[old]
        threading.Thread(target=self._run, args=(job, work), daemon=True, name=f"explore-{channel}").start()
        return job

    def _run(self, job: Job, work) -> None:
        try:
            with self.slots:
                job.report(0.0, "started")
                job.payload = work(job)
                job.state = "done"
        except Cancelled:
            job.state = "cancelled"
        except Exception as exc:  # the page shows it; the server goes on
            job.error = self.error(exc)
            job.state = "error"
            if job.error.get("internal"):
                traceback.print_exc()
        finally:
            job.finished.set()

    def get(self, job_id: str) -> Job | None:
        return self.jobs.get(job_id)

    def cancel_all(self, wait: float = STOP_WAIT) -> None:
        """Cancel every job and wait up to `wait` s for the running ones to stop (a CalculiX solve ends its ccx at
        its next progress report, within about a second: the server's daemon threads would not get to it)."""
        jobs = list(self.jobs.values())
        for job in jobs:
            job.cancel()
        deadline = time.perf_counter() + wait
        for job in jobs:
            job.finished.wait(max(0.0, deadline - time.perf_counter()))


class PathProgress:
    """A model's progress(load_factor, message) mapped to the fraction of `problem`'s load path travelled, within
    `share` (start, end) of the job's progress; `close()` as a progress bar has it."""

    def __init__(self, problem, job: Job, share: tuple[float, float] = (0.0, 1.0)):
        self.total = sum(abs(b - a) for a, b in zip(problem.path, problem.path[1:], strict=False)) or 1.0
        self.job, self.share, self.done, self.last = job, share, 0.0, 0.0

    def __call__(self, load_factor: float, message: str = "") -> None:
        self.done += abs(load_factor - self.last)
        self.last = load_factor
        low, high = self.share
        self.job.report(low + (high - low) * min(1.0, self.done / self.total),
                        f"α = {load_factor:.4g} {message}".strip())

    def close(self) -> None:
        """Nothing to close (compare_case closes the progress of each solve)."""
