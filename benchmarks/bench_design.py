"""Benchmarks of layerjam sweep and fit: this checkout against another one (default: the `main` worktree of this
repository), side by side in one run, each measurement in a fresh process with one BLAS thread.

- sweep, continuum model: `cljm` in small geometry on the paper's FEA cantilever (n = 10 base), a grid of
  pressure × height × layers (`--designs`, default 2·10⁴), with 1 and 2 local worker processes;
- sweep, layer-wise model: `layers` in small geometry, n ≤ 20 (`--layers-designs`, default 100), 1 and 2 workers
  (both sweeps ask geometry small: the vacuum law, the plan printed below each sweep);
- fit, layer-wise model: E and μ of the FEA case with n = 25 from 23 points to 4.6 N made by the finite-n
  continuum variant with 1 % noise, `layers` in small geometry.

Printed: time, designs per minute, the 2-worker / 1-worker ratio, this / other ratio, and whether the tables
agree (2 workers against 1 exactly; this checkout against the other to a relative 1e-9).
Run: python benchmarks/bench_design.py [--against OTHER/src] [--designs N] [--layers-designs N] [--only sweep|fit]
     [--repeats R] (the least times of R runs of each measurement)
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1] / "src"


def base_problem(layers=10):
    import layerjam as lj

    return lj.Problem(beam=lj.Beam(length=40, width=20, height=5, layers=layers, youngs_modulus=300, friction=0.5),
                      pressure=0.1, loads=lj.Loads(tip_force=(0, -4)))


def grid(count: int) -> dict:
    """pressure × height × layers with about `count` designs."""
    layers = 20
    side = max(1, round((count / layers) ** 0.5))
    return {"pressure": f"20kPa:90kPa:{side}", "height": f"2mm:8mm:{max(1, count // (layers * side))}",
            "layers": ",".join(str(n) for n in range(4, 4 + 2 * layers, 2))}


def measure_sweep(kind: str, count: int, workers: int, table_path: str) -> dict:
    import layerjam as lj

    if kind == "cljm":
        vary = grid(count)
    else:
        per = max(1, count // 5)
        vary = {"layers": "4,8,12,16,20", "pressure": f"40kPa:100kPa:{per}"}
    problem = base_problem()
    started, cpu = time.perf_counter(), _cpu()
    table = lj.sweep(problem, vary, model=kind, options={"geometry": "small"}, workers=workers)
    elapsed, cpu = time.perf_counter() - started, _cpu() - cpu
    table.to_pickle(table_path)
    return {"designs": len(table), "time_s": elapsed, "cpu_s": cpu, "errors": int((table["error"] != "").sum()),
            "plans": sorted({re.sub(r"layers = \d+", "layers = n", m) for m in table["model"]}),
            "base_plan": _plan_text(problem, kind)}


def _plan_text(problem, kind: str) -> str:
    """The base design's plan: model, geometry and contact law."""
    from layerjam.planner import plan

    chosen = plan(problem, kind, {"geometry": "small"})
    return f"{chosen.model}, geometry {chosen.geometry}, contact law {chosen.contact_pressure}"


def _cpu() -> float:
    """CPU time (s) of this process (the whole sweep with one worker; worker processes forked by the fork server
    are not this process's children, so with two workers it is not the sweep's)."""
    return time.process_time()


def measure_fit() -> dict:
    import dataclasses

    import numpy as np

    import layerjam as lj
    from layerjam.design.data import from_arrays
    from layerjam.design.fitting import fit

    beam = lj.Beam(length=40, width=20, height=5, layers=25, youngs_modulus=300, friction=0.5)
    loads = np.linspace(0.2, 4.6, 23)
    truth = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0, -4.6)),
                       profile_load_factors=tuple(loads / 4.6))
    r = lj.solve(truth, "cljm", {"geometry": "small"})
    d = np.array([r.deflection[np.flatnonzero(r.load_factor == a)[0]] for a in loads / 4.6])
    d = d * (1 + 0.01 * np.random.default_rng(1).standard_normal(d.size))
    start = lj.Problem(beam=dataclasses.replace(beam, youngs_modulus=400, friction=0.7), pressure=0.1,
                       loads=lj.Loads(tip_force=(0, -4)))
    started, cpu = time.perf_counter(), time.process_time()
    res = fit(start, from_arrays(loads, d), model="layers:geometry=small")
    out = {"time_s": time.perf_counter() - started, "cpu_s": time.process_time() - cpu, "evaluations": res.evaluations,
           "E": res.parameters["youngs_modulus"]["value"], "mu": res.parameters["friction"]["value"]}
    started = time.perf_counter()
    res.curves, res.start_curves  # noqa: B018 - the curves the figures draw (solved inside fit() before)
    return {**out, "curves_s": time.perf_counter() - started}


def run(src: Path, *args) -> dict:
    """One measurement in a fresh process importing layerjam from `src`."""
    env = {**os.environ, "PYTHONPATH": str(src), "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, __file__, "--measure", *map(str, args)], env=env, capture_output=True,
                          text=True, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"measurement {args} with {src} failed:\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def best(src: Path, repeats: int, *args) -> dict:
    """The measurement of `run` repeated, alternating with nothing else: the least wall and CPU times of `repeats`
    runs (the other numbers from the first)."""
    runs = [run(src, *args) for _ in range(max(1, repeats))]
    return {**runs[0], **{k: min(r[k] for r in runs) for k in ("time_s", "cpu_s", "curves_s") if k in runs[0]}}


def same_tables(a_path: str, b_path: str, rtol: float) -> str:
    """'exact', 'within 1e-9' or what differs."""
    import numpy as np
    import pandas as pd

    a, b = pd.read_pickle(a_path), pd.read_pickle(b_path)
    if list(a.columns) != list(b.columns) or len(a) != len(b):
        return f"columns or rows differ ({len(a)} × {len(a.columns)} against {len(b)} × {len(b.columns)})"
    if a.equals(b):
        return "exact"
    worst = 0.0
    for c in a.columns:
        if a[c].dtype.kind in "fi" and b[c].dtype.kind in "fi":
            x, y = a[c].to_numpy(dtype=float), b[c].to_numpy(dtype=float)
            both = np.isnan(x) & np.isnan(y)
            diff = np.abs(x - y) / np.maximum(np.maximum(np.abs(x), np.abs(y)), 1e-300)
            worst = max(worst, float(np.max(np.where(both, 0.0, diff), initial=0.0)))
        elif not a[c].equals(b[c]):
            return f"column {c} differs"
    return f"within {rtol:g} (max {worst:.1e})" if worst <= rtol else f"differs by {worst:.1e} relative"


def other_checkout() -> Path | None:
    """src of the worktree of branch main of this repository, if there is one."""
    try:
        text = subprocess.run(["git", "-C", str(HERE), "worktree", "list", "--porcelain"], capture_output=True,
                              text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    for block in text.split("\n\n"):
        lines = dict(line.split(" ", 1) for line in block.splitlines() if " " in line)
        if lines.get("branch") == "refs/heads/main":
            return Path(lines["worktree"]) / "src"
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", type=Path, default=None, help="src folder of the other checkout")
    parser.add_argument("--designs", type=int, default=20_000)
    parser.add_argument("--layers-designs", type=int, default=100)
    parser.add_argument("--only", choices=("sweep", "fit"), default=None)
    parser.add_argument("--repeats", type=int, default=1, help="runs of each measurement, the least times kept")
    parser.add_argument("--measure", nargs="+", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        kind, *rest = args.measure
        out = measure_fit() if kind == "fit" else measure_sweep(kind, int(rest[0]), int(rest[1]), rest[2])
        print(json.dumps(out))
        return
    other = args.against or other_checkout()
    codes = [("this", HERE)] + ([("other", other)] if other and other.resolve() != HERE else [])
    print(f"this: {HERE}\nother: {other if len(codes) > 1 else 'none'}\n")
    if args.only != "fit":
        _sweeps(codes, args)
    if args.only != "sweep":
        _fit(codes, args.repeats)


def _sweeps(codes, args) -> None:
    print("time: wall clock; cpu: CPU time of the one-worker sweep (the honest number on a loaded machine); "
          "cpu t/o: other's CPU time / this one's")
    print(f"{'sweep':<8} {'code':<6} {'workers':>7} {'designs':>8} {'time s':>8} {'cpu s':>7} {'designs/min':>12} "
          f"{'2w/1w':>6} {'this/other':>10} {'cpu t/o':>7}  tables")
    with tempfile.TemporaryDirectory() as tmp:
        for kind, count in (("cljm", args.designs), ("layers", args.layers_designs)):
            rows = {}
            for workers in (1, 2):
                for name, src in codes:
                    path = f"{tmp}/{kind}-{name}-{workers}.pkl"
                    rows[name, workers] = (best(src, args.repeats, kind, count, workers, path), path)
            for name, _ in codes:
                for workers in (1, 2):
                    m, path = rows[name, workers]
                    rate = m["designs"] / m["time_s"] * 60
                    scaling = rows[name, 1][0]["time_s"] / m["time_s"] if workers == 2 else float("nan")
                    theirs = rows["other", workers][0] if name == "this" and ("other", workers) in rows else None
                    versus = theirs["time_s"] / m["time_s"] if theirs else float("nan")
                    known = theirs and "cpu_s" in theirs and workers == 1
                    cpu = theirs["cpu_s"] / m["cpu_s"] if known else float("nan")
                    own_cpu = m.get("cpu_s", float("nan")) if workers == 1 else float("nan")
                    check = (same_tables(rows[name, 1][1], path, 0.0) + " vs 1 worker" if workers == 2 else
                             same_tables(rows["other", 1][1], path, 1e-9) + " vs other" if name == "this" and
                             ("other", 1) in rows else "")
                    print(f"{kind:<8} {name:<6} {workers:>7} {m['designs']:>8} {m['time_s']:>8.2f} "
                          f"{own_cpu:>7.2f} {rate:>12.4g} {scaling:>6.2f} {versus:>10.2f} "
                          f"{cpu:>7.2f}  {check}" + (f" ({m['errors']} errors)" if m["errors"] else ""))
            first = rows["this", 1][0]
            print(f"{kind:<8} plans of the designs: {'; '.join(first.get('plans', []))} (the base design: "
                  f"{first.get('base_plan', '?')})")
    print()


def _fit(codes, repeats: int) -> None:
    """time: wall time of fit(); cpu: its CPU time (the honest number on a loaded machine); curves: the drawn
    curves of the figures after it (solved inside fit() by checkouts without lazy curves, so near 0 there)."""
    print(f"{'fit (layers, n = 25, small geometry)':<38} {'code':<6} {'time s':>8} {'cpu s':>7} {'curves s':>8} "
          f"{'evaluations':>11} {'E MPa':>12} {'mu':>12} {'this/other':>10} {'cpu t/o':>7}")
    out = {name: best(src, repeats, "fit") for name, src in codes}
    for name, m in out.items():
        other = out.get("other") if name == "this" else None
        versus = other["time_s"] / m["time_s"] if other else float("nan")
        cpu = other.get("cpu_s", float("nan")) / m["cpu_s"] if other and "cpu_s" in m else float("nan")
        print(f"{'':<38} {name:<6} {m['time_s']:>8.2f} {m.get('cpu_s', float('nan')):>7.2f} "
              f"{m.get('curves_s', float('nan')):>8.2f} {m['evaluations']:>11} {m['E']:>12.8g} {m['mu']:>12.8g} "
              f"{versus:>10.2f} {cpu:>7.2f}")


if __name__ == "__main__":
    main()
