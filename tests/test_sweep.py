"""layerjam sweep: rows equal single runs, identical serial / process / Dask tables, resume, failing designs."""

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import layerjam as lj
from figure_check import problems
from layerjam.cli import main
from layerjam.cljm import CljmOptions
from layerjam.design import params as P
from layerjam.design import sweep_tasks, sweeping
from layerjam.design.sweeping import parse_vary

SRC = str(Path(__file__).resolve().parents[1] / "src")
BASE = lj.Problem(beam=lj.Beam(length=40, width=20, height=5, layers=10, youngs_modulus=300, friction=0.5),
                  pressure=0.1, loads=lj.Loads(tip_force=(0, -4)))
GRID = {"pressure": "20kPa:90kPa:4", "layers": "5,10,20"}
FINITE_N = CljmOptions(formulation="finite_n", geometry="small")


def test_fast_rows_equal_single_runs():
    table = lj.sweep(BASE, GRID, model="cljm", options={"geometry": "small"}, workers=1)
    assert len(table) == 12 and (table["error"] == "").all() and table["trusted"].all()
    for _, row in table.iterrows():
        problem = P.apply(BASE, {"pressure": row["pressure_MPa"], "layers": int(row["layers"])})
        r = lj.solve(problem, "cljm", FINITE_N)  # the same plan as the sweep's (the options as an object)
        i = int(np.flatnonzero(r.load_factor == 1.0)[0])
        assert row["deflection_mm"] == pytest.approx(r.tip_deflection[i], rel=1e-12)
        assert row["jammed_stiffness_N_per_mm"] == pytest.approx(r.tip_force[1] / r.tip_deflection[1], rel=1e-12)
        assert row["first_slip_N"] == pytest.approx(r.first_slip, rel=1e-12)
        assert row["full_slip_N"] == pytest.approx(r.full_slip, rel=1e-12)
        assert row["jammed_stiffness_N_per_mm"] == pytest.approx(r.initial_stiffness, rel=1e-12)
        assert row["stiffness_range"] == pytest.approx(row["layers"] ** 2, rel=1e-12)
        assert row["mass_per_area_kg_per_m2"] == pytest.approx(1380 * 5e-3)
    assert table.attrs["fast"] is True and table["model"].iloc[0].startswith("finite-n (layers = ")


def test_one_batch_of_several_lengths_forces_and_heights_equals_single_runs():
    """The batch path shares the geometry's integrals between designs of the same length and force only."""
    base = lj.Problem(beam=BASE.beam, pressure=0.1, loads=lj.Loads(tip_force=(1.0, -4.0)))
    vary = {"length": "30,40", "tip_force": "2,4", "height": "4,6"}
    table = lj.sweep(base, vary, model="cljm:geometry=small", workers=1)
    assert table.attrs["fast"] is True and len(table) == 8
    for _, row in table.iterrows():
        problem = P.apply(base, {"length": row["length_mm"], "tip_force": row["tip_force_N"],
                                 "height": row["height_mm"]})
        r = lj.solve(problem, "cljm", FINITE_N)
        i = int(np.flatnonzero(r.load_factor == 1.0)[0])
        assert row["deflection_mm"] == pytest.approx(r.deflection[i], rel=1e-12)
        assert row["first_slip_N"] == pytest.approx(r.first_slip, rel=1e-12)  # in N of the oblique load
        assert row["full_slip_N"] == pytest.approx(r.full_slip, rel=1e-12)
        assert row["jammed_stiffness_N_per_mm"] == pytest.approx(r.initial_stiffness, rel=1e-12)


def test_slow_rows_equal_single_runs_with_cycle_energy():
    cycle = lj.Problem(beam=BASE.beam, pressure=0.1, loads=BASE.loads, path=(0, 1, -1, 1))
    options = CljmOptions(formulation="continuum", geometry="small")  # a cycle: solved design by design
    table = lj.sweep(cycle, {"friction": "0.4,0.6"}, model="cljm:formulation=continuum+geometry=small", workers=1,
                     at_deflection=1.0)
    for _, row in table.iterrows():
        r = lj.solve(P.apply(cycle, {"friction": row["friction"]}), "cljm", options)
        i = int(np.flatnonzero(r.load_factor == 1.0)[0])
        assert row["deflection_mm"] == r.tip_deflection[i]
        steps = [int(np.flatnonzero(r.load_factor == 1.0)[k]) for k in (0, 1)]
        assert row["dissipated_per_cycle_Nmm"] == pytest.approx(r.dissipated[steps[1]] - r.dissipated[steps[0]])
        # μ = 0.4 slips (Q_slip = 2.67 N < 4 N) and dissipates; μ = 0.6 reaches Q_slip = 4 N only at the peak
        assert (row["dissipated_per_cycle_Nmm"] > 100) if row["friction"] == 0.4 else \
            (abs(row["dissipated_per_cycle_Nmm"]) < 1e-3)
        d, f = r.tip_deflection[:i + 1], r.tip_force[:i + 1]
        assert row["load_at_deflection_N"] == pytest.approx(np.interp(1.0, d, f))


def test_failing_design_is_a_row_with_its_error():
    table = lj.sweep(BASE, {"pressure": "-0.1,0.1"}, workers=1)  # a negative vacuum is rejected
    assert "load.pressure" in table["error"].iloc[0] and np.isnan(table["deflection_mm"].iloc[0])
    assert table["error"].iloc[1] == "" and table["deflection_mm"].iloc[1] > 0


def test_latin_hypercube_is_seeded_and_in_range():
    axes = {"pressure": parse_vary("pressure=20kPa:90kPa:2"), "friction": parse_vary("friction=log:0.1:1:2"),
            "layers": parse_vary("layers=5,10,20")}
    a = lj.sweep(BASE, axes, samples=30, seed=3, workers=1)
    b = lj.sweep(BASE, axes, samples=30, seed=3, workers=1)
    pd.testing.assert_frame_equal(a, b)
    assert a["pressure_MPa"].between(0.02, 0.09).all() and a["friction"].between(0.1, 1).all()
    assert set(a["layers"]) <= {5, 10, 20} and a["pressure_MPa"].nunique() == 30


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_scheduler():
    """A real Dask scheduler and two single-thread workers on loopback, torn down afterwards."""
    from distributed import Client

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=SRC, OPENBLAS_NUM_THREADS="1")
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                                           "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"], env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(address, timeout="5s") as client:
                    client.wait_for_workers(2, timeout=30)
                break
            except (OSError, TimeoutError):
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_serial_processes_localcluster_and_dask_scheduler_give_identical_tables(dask_scheduler):
    fast = {"pressure": "20kPa:90kPa:30", "layers": "log:4:40:40"}  # > 1 chunk of the vectorised path
    slow = {"friction": "0.3:0.7:6"}  # the paper's formulation, solved design by design in chunks of 4
    for vary, model in ((fast, "cljm:geometry=small"), (slow, "cljm:formulation=paper+geometry=small")):
        serial = lj.sweep(BASE, vary, model=model, workers=1)
        assert len(serial) > sweeping.FAST_CHUNK or "paper" in model
        processes = lj.sweep(BASE, vary, model=model, workers=2)
        pd.testing.assert_frame_equal(serial, processes, check_exact=True)
        remote = lj.sweep(BASE, vary, model=model, scheduler=dask_scheduler)
        pd.testing.assert_frame_equal(serial, remote, check_exact=True)
    local = lj.sweep(BASE, slow, model="cljm:formulation=paper+geometry=small", scheduler="local", workers=2)
    pd.testing.assert_frame_equal(serial, local, check_exact=True)


def test_interrupted_and_resumed_equals_uninterrupted(tmp_path, monkeypatch):
    vary = {"friction": "0.3:0.7:10"}
    model = "cljm:formulation=paper+geometry=small"
    whole = lj.sweep(BASE, vary, model=model, workers=1, out=tmp_path / "whole", figures=False)
    calls = {"n": 0}
    real = sweep_tasks.run_chunk

    def interrupted(payload):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(payload)

    monkeypatch.setattr(sweep_tasks, "run_chunk", interrupted)
    with pytest.raises(KeyboardInterrupt):
        lj.sweep(BASE, vary, model=model, workers=1, out=tmp_path / "cut", figures=False)
    assert not (tmp_path / "cut").exists()
    state = tmp_path / ".cut.sweep-state" / "rows.jsonl"
    assert len(state.read_text().splitlines()) == sweeping.SLOW_CHUNK
    monkeypatch.setattr(sweep_tasks, "run_chunk", real)
    resumed = lj.sweep(BASE, vary, model=model, workers=1, out=tmp_path / "cut", resume=True, figures=False)
    assert resumed.attrs["solved"] == 10 - sweeping.SLOW_CHUNK
    pd.testing.assert_frame_equal(whole, resumed, check_exact=True)
    on_disk = [pd.read_csv(tmp_path / name / "designs.csv") for name in ("whole", "cut")]
    pd.testing.assert_frame_equal(*on_disk, check_exact=True)
    assert not state.parent.exists()


def test_cli_sweep_writes_tables_and_charts(tmp_path, capsys):
    case = tmp_path / "case.toml"
    case.write_text('[beam]\nlength = "40 mm"\nwidth = "20 mm"\nheight = "5 mm"\nlayers = 10\n'
                    'youngs_modulus = "300 MPa"\nfriction = 0.5\n[load]\npressure = "0.1 MPa"\n'
                    'tip_force = ["0 N", "-4 N"]\n')
    out = tmp_path / "sw"
    code = main(["sweep", str(case), "--vary", "pressure=20kPa:90kPa:8", "--vary", "layers=5,10,20,30",
                 "--require", "stiffness_range>=50", "--require", "first_slip_N>=2", "--workers", "1",
                 "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    designs = pd.read_csv(out / "designs.csv")
    assert list(designs.columns[:4]) == ["design", "pressure_MPa", "layers", "jammed_stiffness_N_per_mm"]
    assert {"unjammed_stiffness_N_per_mm", "stiffness_range", "first_slip_N", "full_slip_N", "deflection_mm",
            "error", "model", "options"} <= set(designs.columns)
    best = pd.read_csv(out / "best.csv")
    assert len(best) and (best["stiffness_range"] >= 50).all() and (best["first_slip_N"] >= 2).all()
    assert best["pareto"].iloc[0]
    for png in ("metrics_vs_pressure.png", "metrics_vs_layers.png", "slip_map.png", "pareto.png"):
        assert (out / png).stat().st_size > 1000
    assert (out / "designs.parquet").exists()
    code = main(["sweep", str(case), "--vary", "pressure=20kPa:90mm:8", "--out", str(tmp_path / "bad")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--vary pressure" in err


def _designs(stiffness_ranges, first_slips, trusted=None):
    table = pd.DataFrame({"design": range(len(stiffness_ranges)), "pressure_MPa": np.linspace(0.02, 0.09,
                          len(stiffness_ranges)), "layers": [5, 10, 20, 30][:len(stiffness_ranges)],
                          "stiffness_range": stiffness_ranges, "first_slip_N": first_slips,
                          "mass_per_area_kg_per_m2": 6.9, "error": ""})
    for metric in ("jammed_stiffness_N_per_mm", "full_slip_N", "deflection_mm"):
        table[metric] = 1.0 + table["design"]
    if trusted is not None:
        table["trusted"] = trusted
    return table


@pytest.mark.parametrize("noisy", [(400.0000000000001, 400.00000000000006), (400.00000000000006, 400.0000000000001)])
def test_ties_within_round_off_are_ranked_by_design_and_share_the_front(noisy):
    """Designs equal up to round-off (relative 1e-9) tie: neither dominates, the design number ranks them."""
    from layerjam.design.ranking import pareto, rank

    table = _designs([noisy[0], noisy[1], 100.0], [2.0, 2.0 * (1 + 1e-13), 3.0])
    assert list(pareto(table)) == [True, True, True]
    assert list(rank(table)["design"]) == [0, 1, 2]
    table["trusted"] = [False, True, True]
    assert list(rank(table)["design"]) == [1, 2, 0]


def test_designs_csv_numbers_have_10_digits_and_round_off_zeros(tmp_path):
    table = pd.DataFrame({"design": [0, 1], "pressure_MPa": [0.06999999999999999, 0.08],
                          "tip_dx_mm": [-4.8572e-17, 1.5]})
    sweeping.write_table(table, tmp_path / "t.csv")
    assert (tmp_path / "t.csv").read_text().splitlines()[1:] == ["0,0.07,0", "1,0.08,1.5"]


def test_charts_name_axes_show_constants_integer_layers_and_untrusted_rows(tmp_path, monkeypatch):
    import matplotlib.figure

    from layerjam.design.charts import sweep_charts

    drawn = {}
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda fig, path, **kw: drawn.update({Path(path).name: fig}))
    table = _designs([25.0, 100.0, 400.0, 900.0], [1.0, 2.0, 3.0, 4.0], trusted=[True, True, False, True])
    table["mass_per_area_kg_per_m2"] = 0.791016861 + np.array([0, 1e-12, 0, 1e-12])
    sweep_charts(table, ["layers"], tmp_path)
    fig = drawn["metrics_vs_layers.png"]
    fig.canvas.draw()
    ax = next(a for a in fig.axes if a.get_ylabel() == "mass per area (kg/m²)")
    assert ax.get_xlabel() == "layers n" and ax.yaxis.get_offset_text().get_text() == ""
    assert [t.get_text() for t in ax.get_yticklabels()] == ["0.791017"]
    assert all(float(t).is_integer() for t in ax.get_xticks())
    crosses = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert len(crosses) == 1 and list(crosses[0].get_xdata()) == [20]
    assert any(line.get_marker() == "x" for line in drawn["pareto.png"].axes[0].get_lines())
    assert {name: problems(f) for name, f in drawn.items()} == {name: [] for name in drawn}


def test_curve_csv_writes_round_off_as_zero(tmp_path):
    from layerjam.export import write_curve

    result = lj.solve(BASE, "cljm", FINITE_N)
    assert np.max(np.abs(result.tip_dy)) > 1  # mm: -4.9e-17 is round-off in this column
    result.tip_dy[1] = -4.8572e-17
    write_curve(result, tmp_path / "curve.csv")
    row = (tmp_path / "curve.csv").read_text().splitlines()[2].split(",")
    assert row[6] == "0"


def test_curve_csv_writes_a_still_tip_as_zero_beside_the_deflection(tmp_path):
    """A column that is round-off throughout (CalculiX's tip_dx of 1e-18 mm in small geometry) is 0: the
    displacement columns share the scale of the largest displacement."""
    from layerjam.export import write_curve

    result = lj.solve(BASE, "cljm", FINITE_N)
    result.tip_dx[:] = 1.06e-18
    write_curve(result, tmp_path / "curve.csv")
    rows = [line.split(",") for line in (tmp_path / "curve.csv").read_text().splitlines()[1:]]
    assert {row[5] for row in rows} == {"0"} and float(rows[-1][6]) != 0
