"""Run ccx on a deck in a temporary folder: find the executable, report progress, enforce a time limit."""

from __future__ import annotations

import os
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
    solver's error lines if it stopped early (the .dat then holds the increments up to there); `stopped`: ended by
    `watch`, not by ccx."""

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
    `watch(lines)` gets the complete lines ccx has appended to its .dat since the last call; when it returns a
    character offset into the .dat text, ccx is stopped there and the .dat is cut at that offset.

    A run that stops with an *ERROR after converged increments returns them with `error` set; raises
    SolverError when nothing was written, on another non-zero exit, or when `time_limit` (s) is exceeded.
    """
    exe = find_ccx()
    folder = Path(tempfile.mkdtemp(prefix="layerjam-ccx-"))
    try:
        (folder / f"{JOB}.inp").write_text(deck_text)
        env = dict(os.environ)
        env["OMP_NUM_THREADS"] = str(threads or os.cpu_count() or 1)
        env["CCX_NPROC_EQUATION_SOLVER"] = env["OMP_NUM_THREADS"]
        start = time.monotonic()
        with open(folder / "console.log", "w") as console:
            proc = subprocess.Popen([exe, "-i", JOB], cwd=folder, stdout=console, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=env, start_new_session=True)
            seen, read, cut_at = 0, 0, None
            while proc.poll() is None:
                time.sleep(0.2)
                if watch is not None:
                    read, cut_at = _follow(folder / f"{JOB}.dat", read, watch)
                    if cut_at is not None:
                        os.killpg(proc.pid, signal.SIGKILL)
                        proc.wait()
                        break
                done, total = _status(folder / f"{JOB}.sta")
                a = load_factor_at(total) if total is not None else None
                if progress is not None and done != seen:
                    seen = done
                    progress(a or 0.0, f"ccx increment {done}, load factor {a or 0.0:.4g}")
                if time.monotonic() - start > time_limit:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
                    raise SolverError(MODEL, a or 0.0, f"ccx exceeded the time limit of {time_limit:g} s after "
                                      f"{done} increments", "raise solver.time_limit, coarsen solver.mesh_size or "
                                      "use fewer layers")
        seconds = time.monotonic() - start
        log = (folder / "console.log").read_text(errors="replace")
        done, total = _status(folder / f"{JOB}.sta")
        a = (load_factor_at(total) if total is not None else None) or 0.0
        dat_path = folder / f"{JOB}.dat"
        if cut_at is not None:
            dat = dat_path.read_text(errors="replace")[:cut_at]
            return Run(dat, log, seconds, done, folder if keep else None, stopped=True)
        failed = proc.returncode != 0 or "*ERROR" in log
        error = f"ccx failed (exit code {proc.returncode}): " + _tail(log) if failed else ""
        if not dat_path.exists() or (failed and "*ERROR" not in log):
            raise SolverError(MODEL, a, error or "ccx wrote no results",
                              "see docs/fea.md; a smaller solver.max_increment or a softer penalty often helps")
        if progress is not None:
            progress(a, f"ccx finished: {done} increments in {seconds:.1f} s, load factor {a:.4g}")
        return Run(dat_path.read_text(errors="replace"), log, seconds, done, folder if keep else None, error)
    finally:
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)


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
