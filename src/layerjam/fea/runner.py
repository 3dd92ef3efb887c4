"""Run ccx on a deck in a temporary folder: find the executable, report progress, enforce a time limit, and end
ccx with the run on every path out of it."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..errors import SolverError

MODEL = "calculix"
JOB = "layerjam"
#: executable names tried in order after the LAYERJAM_CCX environment variable
NAMES = ("ccx", "ccx_2.20")
#: seconds between polls of the running ccx
POLL = 0.2
#: seconds between progress reports while ccx works on one increment (a report may raise to cancel the run)
HEARTBEAT = 1.0
#: seconds between ccx's SIGTERM and SIGKILL when a run ends before ccx does
GRACE = 2.0
#: the time at the end of a .dat table header
_TIME = re.compile(r"\band time\s+(\S+)\s*$", re.MULTILINE)
INSTALL_HINT = ("install CalculiX 2.20 with `apt-get install calculix-ccx` (Debian/Ubuntu) or put ccx on PATH, "
                "or set LAYERJAM_CCX to the executable")


class CcxNotFoundError(SolverError):
    """The CalculiX executable could not be found."""


def find_ccx() -> str:
    """Path of the ccx executable: $LAYERJAM_CCX, else `ccx` or `ccx_2.20` on PATH."""
    env = os.environ.get("LAYERJAM_CCX")
    if env:
        found = shutil.which(env)
        if found:
            return found
        raise CcxNotFoundError(MODEL, 0.0, f"LAYERJAM_CCX={env!r} is not an executable", INSTALL_HINT)
    for name in NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise CcxNotFoundError(MODEL, 0.0, "the CalculiX solver ccx was not found (tried " + ", ".join(NAMES) + ")",
                           INSTALL_HINT)


@dataclass
class Run:
    """Output of one ccx run: the .dat text, the solver's console log, wall time (s), increments done, and the
    solver's error lines if it stopped early or the time limit if it was reached (the .dat then holds the increments
    up to there); `stopped`: ended by `watch`, not by ccx."""

    dat: str
    log: str
    seconds: float
    increments: int
    workdir: Path | None
    error: str = ""
    stopped: bool = False


def run(deck_text: str, load_factor_at: Callable[[float], float | None], *, time_limit: float, threads: int = 1,
        progress: Callable[[float, str], None] | None = None, keep: bool = False,
        watch: Callable[[str], int | None] | None = None) -> Run:
    """Run ccx on `deck_text`; `load_factor_at(total_time)` maps solver time to the load factor for messages.
    `progress(load_factor, message)` is called at each converged increment and at least every `HEARTBEAT` s; it
    may raise to cancel the run. `watch(lines)` gets the complete lines ccx has appended to its .dat since the
    last call; when it returns a character offset into the .dat text, ccx is stopped there and the .dat is cut at
    that offset.

    ccx runs in its own process group, ended with the run on every path out of it (a return, the time limit, an
    exception from `progress` or `watch`, KeyboardInterrupt): SIGTERM, then SIGKILL after `GRACE` s; the work
    folder is removed once ccx is gone (kept with `keep`). A run that stops with an *ERROR after converged
    increments, or that reaches `time_limit` (s), returns the increments written whole with `error` set; raises
    SolverError when nothing was written or on another non-zero exit.
    """
    exe = find_ccx()
    folder = Path(tempfile.mkdtemp(prefix="layerjam-ccx-"))
    proc = None
    try:
        (folder / f"{JOB}.inp").write_text(deck_text)
        env = dict(os.environ)
        env["OMP_NUM_THREADS"] = str(threads or os.cpu_count() or 1)
        env["CCX_NPROC_EQUATION_SOLVER"] = env["OMP_NUM_THREADS"]
        start = time.monotonic()
        with open(folder / "console.log", "w") as console:
            proc = subprocess.Popen([exe, "-i", JOB], cwd=folder, stdout=console, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=env, start_new_session=True)
            cut_at, limited = _follow_run(proc, folder, load_factor_at, time_limit, progress, watch)
            end(proc)
        seconds = time.monotonic() - start
        log = (folder / "console.log").read_text(errors="replace")
        done, total = _status(folder / f"{JOB}.sta")
        a = (load_factor_at(total) if total is not None else None) or 0.0
        dat_path = folder / f"{JOB}.dat"
        if cut_at is not None:
            dat = dat_path.read_text(errors="replace")[:cut_at]
            return Run(dat, log, seconds, done, folder if keep else None, stopped=True)
        if limited:
            dat = whole_increments(dat_path.read_text(errors="replace")) if dat_path.exists() else ""
            return Run(dat, log, seconds, done, folder if keep else None,
                       f"ccx exceeded the time limit of {time_limit:g} s after {done} increments (raise "
                       "solver.time_limit, coarsen solver.mesh_size or use fewer layers)")
        failed = proc.returncode != 0 or "*ERROR" in log
        error = f"ccx failed (exit code {proc.returncode}): " + _tail(log) if failed else ""
        if not dat_path.exists() or (failed and "*ERROR" not in log):
            raise SolverError(MODEL, a, error or "ccx wrote no results",
                              "see docs/fea.md; a smaller solver.max_increment or a softer penalty often helps")
        if progress is not None:
            progress(a, f"ccx finished: {done} increments in {seconds:.1f} s, load factor {a:.4g}")
        return Run(dat_path.read_text(errors="replace"), log, seconds, done, folder if keep else None, error)
    finally:
        if proc is not None:
            end(proc)
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)


def _follow_run(proc: subprocess.Popen, folder: Path, load_factor_at, time_limit: float, progress,
                watch) -> tuple[int | None, bool]:
    """Poll ccx until it exits, `watch` cuts the .dat (its offset) or `time_limit` is reached (True)."""
    start = last_report = time.monotonic()
    seen, read = 0, 0
    while proc.poll() is None:
        time.sleep(POLL)
        if watch is not None:
            read, cut_at = _follow(folder / f"{JOB}.dat", read, watch)
            if cut_at is not None:
                return cut_at, False
        if time.monotonic() - start > time_limit:
            return None, True
        if progress is not None:
            done, total = _status(folder / f"{JOB}.sta")
            if done != seen or time.monotonic() - last_report >= HEARTBEAT:
                seen, last_report = done, time.monotonic()
                a = (load_factor_at(total) if total is not None else None) or 0.0
                progress(a, f"ccx increment {done}, load factor {a:.4g}")
    return None, False


def end(proc: subprocess.Popen, grace: float = GRACE) -> None:
    """Stop ccx and its process group if it still runs: SIGTERM, SIGKILL after `grace` s (or at a second
    KeyboardInterrupt), and reap it."""
    if proc.poll() is not None:
        return
    _signal(proc.pid, signal.SIGTERM)
    try:
        proc.wait(grace)
    except BaseException as exc:  # the grace ran out, or the caller was interrupted again: no more waiting
        _signal(proc.pid, signal.SIGKILL)
        proc.wait()
        if not isinstance(exc, subprocess.TimeoutExpired):
            raise


def _signal(group: int, number: int) -> None:
    try:
        os.killpg(group, number)
    except ProcessLookupError:  # already gone
        pass


def whole_increments(text: str) -> str:
    """The .dat text of a ccx run stopped at an arbitrary moment up to its last increment written whole: cut at its
    last line end, then before its last increment unless that one has the tables of the increment before it, the
    last of them (not a contact table, whose length varies) as long as before."""
    text = text[:text.rfind("\n") + 1]
    found = list(_TIME.finditer(text))
    heads = [text.rfind("\n", 0, m.start()) + 1 for i, m in enumerate(found)
             if i == 0 or float(m.group(1)) != float(found[i - 1].group(1))]  # the first table of each increment
    if len(heads) < 2:  # nothing to compare the last increment with
        return ""
    last, before = _tables(text[heads[-1]:]), _tables(text[heads[-2]:heads[-1]])
    same = [name for name, _ in last] == [name for name, _ in before]
    if same and "contact stress" not in last[-1][0] and last[-1][1] == before[-1][1]:
        return text
    return text[:heads[-1]]


def _tables(text: str) -> list[tuple[str, int]]:
    """(header without its time, number of data rows) of each table of a .dat excerpt."""
    out: list[tuple[str, int]] = []
    for line in text.splitlines():
        match = _TIME.search(line)
        if match:
            out.append((line[:match.start()], 0))
        elif line.strip() and out:
            out[-1] = (out[-1][0], out[-1][1] + 1)
    return out


def _follow(dat: Path, read: int, watch: Callable[[str], int | None]) -> tuple[int, int | None]:
    """Hand the complete lines appended to `dat` after character `read` to `watch`: (characters read, its
    answer)."""
    try:
        with dat.open("rb") as handle:
            handle.seek(read)
            chunk = handle.read().decode("ascii", errors="replace")  # ASCII: characters are bytes
    except OSError:
        return read, None
    end = chunk.rfind("\n") + 1
    return (read + end, watch(chunk[:end])) if end else (read, None)


def _status(sta: Path) -> tuple[int, float | None]:
    """(converged increments, last total time) from a ccx .sta file."""
    try:
        lines = sta.read_text(errors="replace").splitlines()
    except OSError:
        return 0, None
    rows = []
    for line in lines:
        parts = line.split()
        if len(parts) >= 7 and parts[0].isdigit():
            try:
                rows.append(float(parts[4]))
            except ValueError:
                continue
    return len(rows), (rows[-1] if rows else None)


def _tail(log: str, count: int = 4) -> str:
    lines = [line.strip() for line in log.splitlines() if line.strip()]
    errors = [i for i, line in enumerate(lines) if "*ERROR" in line]
    chosen = lines[errors[0]:errors[0] + count] if errors else lines[-count:]
    return " | ".join(chosen) if chosen else "no output"
