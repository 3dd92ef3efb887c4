"""Results folders written atomically (a fresh folder swapped in whole when complete, under a lock, with Ctrl-C
held back during the swap) and file-name-safe names."""

from __future__ import annotations

import contextlib
import glob
import os
import secrets
import shutil
import signal
import tempfile
from collections.abc import Iterator
from pathlib import Path

try:
    import fcntl
except ImportError:  # not on Windows
    fcntl = None

from .errors import InputError

#: file in every results folder, so that an existing folder is only replaced if it holds earlier results
MARKER = ".layerjam-results"
EARLIER_RESULTS = (MARKER, "summary.json", "comparison.txt")


@contextlib.contextmanager
def atomic_directory(target: str | Path) -> Iterator[Path]:
    """Yield a fresh temporary folder beside `target`; on success it replaces `target` as a whole.

    The swap runs under a lock on the parent folder with Ctrl-C held back, so that readers see either the
    earlier results or the new ones. Leftovers of killed runs (`.NAME.partial-PID-*`, `.NAME.old-PID-*` of a
    process that is gone) are removed first, and earlier results caught mid-swap are put back.
    """
    target = check_target(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    with _locked(target.parent):
        _remove_leftovers(target)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-{os.getpid()}-", dir=target.parent))
    try:
        (work / MARKER).write_text("results written by layerjam\n", encoding="utf-8")
        yield work
        with _locked(target.parent), _signals_held():
            _swap(work, target)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise


def check_target(target: str | Path) -> Path:
    """The absolute path of results folder `target` if writing it may replace what is there, else InputError."""
    target = Path(target).resolve()
    if target.exists() and not target.is_dir():
        raise InputError("output folder", f"{str(target)!r} is a file; give a folder for the results")
    if target == Path.cwd().resolve() or target in Path.cwd().resolve().parents:
        raise InputError("output folder", f"{str(target)!r} is or contains the current folder; give a folder "
                         "of its own for the results")
    if target.is_dir() and any(target.iterdir()) and not any((target / n).exists() for n in EARLIER_RESULTS):
        raise InputError("output folder", f"{str(target)!r} holds files that are not layerjam results and "
                         "would be replaced; give a new folder")
    return target


def _swap(work: Path, target: Path) -> None:
    if not target.exists():
        os.replace(work, target)
        return
    old = target.parent / f".{target.name}.old-{os.getpid()}-{secrets.token_hex(4)}"
    os.replace(target, old)
    os.replace(work, target)
    shutil.rmtree(old, ignore_errors=True)


def _remove_leftovers(target: Path) -> None:
    """Delete the temporary folders of runs on `target` whose process is gone; restore earlier results that
    a run killed between its two renames left as `.NAME.old-PID-*`."""
    for path in sorted(target.parent.glob(f".{glob.escape(target.name)}.*-*")):
        kind, _, rest = path.name[len(target.name) + 2:].partition("-")
        if kind not in ("partial", "old") or not path.is_dir() or _alive(rest.partition("-")[0]):
            continue
        if kind == "old" and not target.exists():
            os.replace(path, target)
        else:
            shutil.rmtree(path, ignore_errors=True)


def _alive(pid: str) -> bool:
    """Whether process `pid` runs (a folder name without a process id counts as not running)."""
    if not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process, or a platform without signal 0
        return True
    return True


@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """An exclusive lock on `folder` between layerjam processes (where the platform has flock)."""
    if fcntl is None:
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold back SIGINT and SIGTERM (delivered when the block ends), where the platform allows it."""
    held = {signal.SIGINT, signal.SIGTERM}
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def slug(text: str) -> str:
    """A file-name-safe form of a model label: runs of other characters become one '-'."""
    return "-".join("".join(c if c.isalnum() else " " for c in text).split())


