"""CalculiX runs that stop cleanly: ccx ends with the run on Ctrl-C, on a cancel from the caller (a progress report
that raises, the explorer's cancel) and on the time limit, and its work folder is removed (needs ccx)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from layerjam.explore.jobs import Jobs, PathProgress
from layerjam.fea import FeaOptions, deck, runner, solve

pytestmark = [pytest.mark.ccx, pytest.mark.skipif(
    shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
    reason="CalculiX ccx not installed (apt-get install calculix-ccx)")]

#: a run of a hundred increments of about a second each: every test stops it within seconds
LONG = lj.paper_fea(layers=10, tip_force=4.0)
LONG_OPTIONS = FeaOptions(mesh_size=1.0, max_increment=0.01)


def ccx_in(folder: Path) -> list[int]:
    """Ids of the processes whose working directory is inside `folder` (the ccx of runs whose temporary folders
    are made there)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                cwd = os.readlink(entry / "cwd")
            except OSError:  # gone, or not ours
                continue
            if cwd.startswith(str(folder) + os.sep):
                found.append(int(entry.name))
    return found


def alive(pid: int) -> bool:
    """Whether process `pid` runs (a zombie does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_for(condition, seconds: float = 60.0) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.1)
    return False


@pytest.fixture
def scratch(tmp_path, monkeypatch) -> Path:
    """A folder that receives the run's temporary work folder (tempfile's directory for this test)."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


@pytest.mark.parametrize("keep", [False, True])
def test_ctrl_c_ends_ccx(tmp_path, keep):
    """SIGINT to a Python process inside `runner.run`: KeyboardInterrupt, ccx gone when the process exits, the work
    folder removed, or kept with its files (`keep`; before, ccx ran on there to the end of its run)."""
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    script = textwrap.dedent(f"""
        import signal, tempfile
        signal.signal(signal.SIGINT, signal.default_int_handler)  # pytest-xdist's workers ignore SIGINT
        tempfile.tempdir = {str(scratch)!r}
        import layerjam as lj
        from layerjam.fea import FeaOptions, deck, runner
        d = deck.write(lj.paper_fea(layers=10, tip_force=4.0), FeaOptions(mesh_size=1.0, max_increment=0.01))
        def started(a, message):
            print("running", flush=True)
        runner.run(d.text, d.load_factor, time_limit=300, progress=started, keep={keep})
    """)
    env = dict(os.environ, PYTHONPATH=str(Path(lj.__file__).parents[1]))
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=env)
    try:
        assert [child.stdout.readline().strip() for _ in range(2)] == ["running"] * 2  # ccx at work for 1 s
        ccx = ccx_in(scratch)
        assert ccx  # the test sees the run's ccx
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=30)
    finally:
        child.kill()
    assert "KeyboardInterrupt" in err
    assert not any(alive(pid) for pid in ccx) and ccx_in(scratch) == []
    folders = list(scratch.iterdir())
    assert [(folder / "layerjam.inp").exists() for folder in folders] == ([True] if keep else [])


def test_a_progress_report_that_raises_cancels_the_run(scratch):
    """The caller's cancel hook: a progress report that raises (it is called at least every second while ccx
    works on one increment) stops ccx and removes the folder; the exception reaches the caller."""
    class Stop(Exception):
        pass

    reports = []

    def progress(a, message):
        reports.append(message)
        if ccx_in(scratch):
            raise Stop()

    d = deck.write(LONG, LONG_OPTIONS)
    with pytest.raises(Stop):
        runner.run(d.text, d.load_factor, time_limit=300, progress=progress)
    assert reports and ccx_in(scratch) == [] and list(scratch.iterdir()) == []


def test_the_explorers_cancel_ends_ccx(scratch):
    """A CalculiX solve in an explorer job: cancelling the job ends ccx within seconds; `cancel_all` (the
    server's close) waits for it."""
    def work(job):
        solve(LONG, LONG_OPTIONS, PathProgress(LONG, job))
        return {}

    jobs = Jobs(lambda exc: {"message": str(exc)})
    for close in (False, True):
        job = jobs.submit("main", work)
        assert wait_for(lambda: ccx_in(scratch), 60)
        if close:
            jobs.cancel_all()
        else:
            job.cancel()
            assert job.finished.wait(10)
        assert job.state == "cancelled" and ccx_in(scratch) == [] and list(scratch.iterdir()) == []


def test_end_kills_what_ignores_sigterm():
    """A child that ignores SIGTERM is killed after the grace; one that has exited is left alone."""
    stubborn = subprocess.Popen(["sh", "-c", "trap '' TERM; while :; do sleep 0.05; done"], start_new_session=True)
    time.sleep(0.3)  # the trap is set
    start = time.monotonic()
    runner.end(stubborn, grace=0.5)
    assert stubborn.returncode == -signal.SIGKILL and 0.5 <= time.monotonic() - start < 5
    done = subprocess.Popen(["true"], start_new_session=True)
    done.wait()
    runner.end(done)
    assert done.returncode == 0


TIME_LIMITED = """
[beam]
length = "40 mm"
width = "20 mm"
height = "2 mm"
layers = 4
youngs_modulus = "300 MPa"
friction = 0.5
[load]
pressure = "0.1 MPa"
tip_force = ["0 N", "-2 N"]
[solver]
model = "calculix"
mesh_size = "2 mm"
max_increment = 0.005
time_limit = 4
[output]
figures = false
"""


def test_run_stopped_by_the_time_limit_writes_its_curve(tmp_path, capsys):
    """`layerjam run` of a ccx run of 200 increments (about 20 s) under a 4 s limit: exit code 3, the curve up to
    the stop in curve.csv (the stuck branch: deflection proportional to the load), summary.json partial with the
    reason."""
    from layerjam.cli import main

    case = tmp_path / "case.toml"
    case.write_text(TIME_LIMITED, encoding="utf-8")
    code = main(["run", str(case), "--out", str(tmp_path / "out")])
    assert code == 3 and "time limit of 4 s" in capsys.readouterr().err
    curve = np.genfromtxt(tmp_path / "out" / "curve.csv", delimiter=",", names=True)
    load, deflection = curve["load_N"], curve["deflection_mm"]
    assert len(load) >= 3 and load[0] == 0 and np.all(np.diff(load) > 0) and load[-1] < 2.0
    np.testing.assert_allclose(deflection[1:] / load[1:], deflection[1] / load[1], rtol=1e-3)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["partial"] is True and any("time limit" in flag for flag in summary["flags"])
