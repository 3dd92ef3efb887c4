"""Faults: a solver that cannot converge, Ctrl-C and SIGTERM mid-run, a process killed mid-write, a writer that
fails half-way, leftovers of killed runs. Earlier results always stay intact and nothing is half-written."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import layerjam as lj
from conftest import FEA_CASE
from layerjam import demo, export, files, paper_fea
from layerjam.cli import main
from layerjam.cljm import CljmOptions, solve
from layerjam.errors import SolverError

CASE = FEA_CASE + """
[solver]
geometry = "small"
{solver}
[output]
figures = false
"""
FAST = "sections = 41"
DEAD_PID = 999_999_999  # above any pid_max


def case_file(folder: Path, solver: str = FAST, name: str = "case.toml") -> Path:
    path = folder / name
    path.write_text(CASE.format(solver=solver), encoding="utf-8")
    return path


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".partial-" in p.name or ".old-" in p.name)


@pytest.fixture
def earlier(tmp_path, capsys) -> Path:
    """A results folder from a successful run."""
    out = tmp_path / "out"
    assert main(["run", str(case_file(tmp_path, name="first.toml")), "--out", str(out)]) == 0
    capsys.readouterr()
    return out


def test_solver_that_runs_out_of_steps_stops_with_solver_error(tmp_path, capsys, earlier):
    with pytest.raises(SolverError) as info:
        solve(paper_fea(10, 4.0), CljmOptions(geometry="small", sections=41, max_steps=3))  # past first slip
    message = str(info.value)
    assert "cljm" in message and "load factor" in message and "solver.max_steps" in message and "\n" not in message
    before = snapshot(earlier)
    code = main(["run", str(case_file(tmp_path, FAST + "\nmax_steps = 3")), "--out", str(earlier)])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 3 and len(lines) == 1 and lines[0].startswith("layerjam: solver error: model 'cljm' stopped at")
    # the curve up to where the solver stopped replaces the earlier results as a whole, marked partial (issue 12)
    after = snapshot(earlier)
    assert after != before and set(after) == set(before) and leftovers(earlier.parent) == []
    assert b'"partial": true' in after["summary.json"] and after["curve.csv"].count(b"\n") == 1 + 4


def test_failed_writer_leaves_earlier_results_and_no_partial_folder(tmp_path, capsys, earlier, monkeypatch):
    before = snapshot(earlier)
    real = export._write_csv

    def half_then_fail(path, header, rows):
        if path.name.endswith("fields.csv"):
            real(path, header, (row for i, row in enumerate(rows) if i < 10))
            raise OSError(28, "No space left on device")
        real(path, header, rows)

    monkeypatch.setattr(export, "_write_csv", half_then_fail)
    code = main(["run", str(case_file(tmp_path)), "--out", str(earlier)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "No space left on device" in err[0]
    code = main(["compare", str(case_file(tmp_path)), "--models", "cljm,cljm:formulation=paper+blocks", "--out",
                 str(earlier), "--no-figures"])
    assert code == 1 and len(capsys.readouterr().err.strip().splitlines()) == 1
    assert snapshot(earlier) == before and leftovers(tmp_path) == []


def test_failed_demo_leaves_earlier_results(tmp_path, capsys, earlier, monkeypatch):
    before = snapshot(earlier)
    cljm = demo.models.get("cljm")
    monkeypatch.setattr(demo, "_variants", lambda: [("cljm (small)", cljm, CljmOptions(geometry="small",
                                                                                     sections=41))])
    calls = []

    def fail_on_second(result, folder, **kwargs):
        calls.append(folder)
        if len(calls) == 2:
            raise KeyboardInterrupt
        export.write_result(result, folder, **kwargs)

    monkeypatch.setattr(demo, "write_result", fail_on_second)
    monkeypatch.setattr("layerjam.plot.comparison_figures", lambda *args, **kwargs: None)
    assert main(["demo", "--out", str(earlier)]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert snapshot(earlier) == before and leftovers(tmp_path) == []


def test_leftovers_of_killed_runs_are_cleaned_and_mid_swap_results_restored(tmp_path, earlier):
    before = snapshot(earlier)
    stale = tmp_path / f".out.partial-{DEAD_PID}-abc"
    stale.mkdir()
    (stale / "fields.csv").write_text("step,load_fa")
    legacy = tmp_path / ".out.partial-x1y2z3"  # the name of an older version, without a process id
    legacy.mkdir()
    running = tmp_path / f".out.partial-{os.getppid()}-def"  # a process that still runs: left alone
    running.mkdir()
    with files.atomic_directory(earlier) as work:
        (work / "summary.json").write_text("{}")
    assert leftovers(tmp_path) == [running.name] and snapshot(earlier) != before
    # a run killed between its two renames left the earlier results as .out.old-PID-*
    os.replace(earlier, tmp_path / f".out.old-{DEAD_PID}-0a1b")
    with pytest.raises(RuntimeError), files.atomic_directory(earlier):
        raise RuntimeError("solver blew up")
    assert (earlier / "summary.json").read_text() == "{}" and leftovers(tmp_path) == [running.name]


def slow_run(tmp_path: Path, solver: str, out: Path) -> subprocess.Popen:
    case = case_file(tmp_path, solver, name="slow.toml")
    # a shell that starts jobs in the background (as CI may) makes them ignore SIGINT, and Python keeps an
    # ignored SIGINT ignored: give the child the default disposition, as a terminal would
    return subprocess.Popen([sys.executable, "-m", "layerjam.cli", "run", str(case), "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def wait_for(condition, proc: subprocess.Popen, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert proc.poll() is None, f"the run ended early: {proc.communicate()}"
        assert time.monotonic() < deadline, "the run did not get there in time"
        time.sleep(0.05)


def memory(pid: int) -> float:
    """Resident memory of process `pid`, bytes (Linux)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return 1024.0 * int(line.split()[1])
    return 0.0


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux /proc to see the solve under way")
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])
def test_signal_mid_solve_stops_cleanly(tmp_path, earlier, sig, code, word):
    before = snapshot(earlier)
    proc = slow_run(tmp_path, "sections = 200001\nmax_step = 1e-4", earlier)
    wait_for(lambda: memory(proc.pid) > 400e6, proc)  # the history of ~20 steps: imports done, well into the solve
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    lines = [line.rsplit("\r", 1)[-1].strip() for line in stderr.split("\n")]  # the last state of a bar
    lines = [line for line in lines if line]
    assert proc.returncode == code and stdout == ""
    assert len(lines) == 1 and lines[0].startswith(f"layerjam: {word}") and "Traceback" not in stderr, stderr
    assert snapshot(earlier) == before and leftovers(tmp_path) == []


def test_sigkill_mid_write_leaves_earlier_results_and_a_later_run_works(tmp_path, capsys, earlier):
    before = snapshot(earlier)
    proc = slow_run(tmp_path, "sections = 20001\nmax_step = 0.01", earlier)

    def writing_fields():
        return any(p.stat().st_size > 100_000 for p in tmp_path.glob(".out.partial-*/fields.csv"))

    wait_for(writing_fields, proc)
    proc.kill()
    proc.communicate(timeout=30)
    assert snapshot(earlier) == before
    assert len(leftovers(tmp_path)) == 1  # the killed run's temporary folder
    assert main(["run", str(case_file(tmp_path)), "--out", str(earlier)]) == 0
    assert leftovers(tmp_path) == [] and (earlier / "fields.csv").exists()


def test_layers_that_stop_part_way_return_the_curve_so_far():
    """A layer-wise solve that cannot go on carries its solved steps (the CLI writes them, marked partial)."""
    from layerjam.layers import LayersOptions

    problem = lj.paper_fea(10, 5.5)
    with pytest.raises(lj.SolverError) as info:
        # the curvature law: the vacuum law's event walk solves small geometry without Newton iterations
        lj.solve(problem, "layers", LayersOptions(max_iterations=3, max_cuts=0, contact_pressure="curvature"))
    partial = info.value.partial
    assert partial is not None and 2 <= partial.steps and partial.load_factor[-1] == info.value.load_factor < 1
    assert partial.deflection[-1] > 0


def test_calculix_rejects_the_unpressed_stack_by_name():
    with pytest.raises(lj.UnsupportedFeatureError, match="load.pressure = 0"):
        lj.solve(lj.Problem(beam=lj.paper_fea().beam, pressure=0.0, loads=lj.Loads(tip_force=(0, -1))), "calculix")
