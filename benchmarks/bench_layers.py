"""Speed of the layer-wise stick–slip model against main's code, side by side in one run, one BLAS thread.

Cases (issue 18): the paper's FEA cantilever with n = 25 (400 elements, 0 → 5.5 N) in small geometry (100 steps),
its cycle 0 → 1 → 0 → −1 → 0 (100 steps per segment), large geometry with both contact laws (50 steps), and
Caruso's strip (examples/three_point_caruso.toml) with the default mesh, to 9 N and to 2 N.

Targets (issue 18), each printed as PASS or MISS at the end: small geometry ≤ 20 factorisations, large geometry
≤ 60, large geometry with the curvature law ≤ 100, the cycle ≤ 3× its monotonic curve (CPU time), Caruso's strip
to 2 N ≤ 15 factorisations. (The element without the chord mode, ≤ 0.2 % at the default mesh in full jamming on
every support and example, is checked by tests/test_layers_mesh.py, not here.)

Run: python benchmarks/bench_layers.py [--repeats R] [--ref main]. Each case runs in a fresh subprocess for this
worktree's `src` and for a copy of `git archive <ref> src` (alternating, best CPU time of R runs). Every child also
times one scipy banded Cholesky (`cholesky_banded`, median of 30) of its own system's size (dofs, half-bandwidth),
so each case prints its CPU time, that time as a multiple of one factorisation measured in the same process, and
the ratio to the reference code. OPENBLAS_NUM_THREADS etc. are set to 1 before numpy is imported (parent, children).
"""

from __future__ import annotations

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent.parent
CASES = ("small", "cycle", "large", "large_curvature", "caruso", "caruso_2N")
#: the issue's targets: case → largest CPU time in factorisations of the same size (`factorisation_cpu`)
TARGETS = {"small": 20.0, "large": 60.0, "large_curvature": 100.0, "caruso_2N": 15.0}
#: largest CPU time of the cycle as a multiple of its monotonic curve ("small")
CYCLE_TARGET = 3.0


def problem_of(case: str):
    """(problem, options) of a benchmark case."""
    from layerjam import cases
    from layerjam.config import load_case
    from layerjam.layers import LayersOptions

    if case == "small":
        return cases.paper_fea(layers=25), LayersOptions(geometry="small", elements=400, steps=100)
    if case == "cycle":
        return (cases.paper_fea(layers=25, path=(0.0, 1.0, 0.0, -1.0, 0.0)),
                LayersOptions(geometry="small", elements=400, steps=100))
    if case in ("large", "large_curvature"):
        contact = "curvature" if case == "large_curvature" else "vacuum"
        return cases.paper_fea(layers=25), LayersOptions(geometry="large", contact_pressure=contact, elements=400,
                                                         steps=50)
    problem = load_case(HERE / "examples" / "three_point_caruso.toml").problem
    if case == "caruso_2N":
        problem = cases.caruso_strip(force=2.0)
    return problem, LayersOptions(geometry="small")


def factorisation_cpu(ndof: int, kd: int, repeats: int = 30) -> float:
    """Median CPU time (s) of one scipy banded Cholesky (`scipy.linalg.cholesky_banded`, upper storage as scipy
    keeps it) of a positive definite band of `ndof` unknowns and half-bandwidth kd."""
    import numpy as np
    from scipy.linalg import cholesky_banded

    rng = np.random.default_rng(0)
    band = rng.uniform(-1.0, 1.0, (kd + 1, ndof))
    band[kd] = 2.0 * (kd + 1)  # the diagonal (diagonally dominant)
    times = []
    for _ in range(repeats):
        clock = time.process_time()
        cholesky_banded(band)
        times.append(time.process_time() - clock)
    return float(np.median(times))


def child(case: str) -> None:
    """Solve one case (after a warm-up run) and print its timings and counters as JSON."""
    import layerjam as lj

    problem, options = problem_of(case)
    lj.solve(problem, "layers", options)  # warm-up: imports, caches, compiled kernels
    clock, wall = time.process_time(), time.perf_counter()
    result = lj.solve(problem, "layers", options)
    cpu, wall = time.process_time() - clock, time.perf_counter() - wall
    info = result.info
    print(json.dumps({"cpu": cpu, "wall": wall, "factor": factorisation_cpu(info["dofs"], info["half_bandwidth"]),
                      "dofs": info["dofs"], "kd": info["half_bandwidth"], "elements": info["elements"],
                      "iterations": info["newton_iterations"], "factorisations": info["factorisations"],
                      "steps": result.steps - 1, "deflection": float(result.deflection[-1])}))


def run(src: Path, case: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, __file__, "--child", case], env=env, capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--child")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--ref", default="main")
    parser.add_argument("--cases", default=",".join(CASES))
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(HERE), "archive", args.ref, "src"], capture_output=True,
                                 check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        codes = {"this": HERE / "src", args.ref: Path(tmp) / "src"}
        print(f"layers model, CPU time, one BLAS thread, best of {args.repeats}; × fact = CPU time / one "
              f"cholesky_banded of the same size in the same process; ratio = this / {args.ref}")
        print(f"{'case':<16s} {'code':<6s} {'CPU s':>7s} {'× fact':>7s} {'fact ms':>7s} {'dofs':>6s} {'kd':>3s} "
              f"{'iter':>5s} {'facts':>5s} {'deflection mm':>14s}")
        monotonic = {}
        for case in args.cases.split(","):
            best = {}
            for _ in range(args.repeats):
                for code, src in codes.items():
                    row = run(src, case)
                    if code not in best or row["cpu"] < best[code]["cpu"]:
                        best[code] = row
            for code, row in best.items():
                print(f"{case:<16s} {code:<6s} {row['cpu']:7.3f} {row['cpu'] / row['factor']:7.1f} "
                      f"{1e3 * row['factor']:7.2f} {row['dofs']:6d} {row['kd']:3d} {row['iterations']:5d} "
                      f"{row['factorisations']:5d} {row['deflection']:14.8f}")
            ratio = best["this"]["cpu"] / best[args.ref]["cpu"]
            change = best["this"]["deflection"] / best[args.ref]["deflection"] - 1
            print(f"{'':<16s} ratio this / {args.ref}: {ratio:5.2f}; deflection change {change:+.2e}")
            monotonic[case] = best
            if case == "cycle" and "small" in monotonic:
                for code in codes:
                    print(f"{'':<16s} {code}: cycle / monotonic = "
                          f"{best[code]['cpu'] / monotonic['small'][code]['cpu']:5.2f}")
        verdicts(monotonic)


def verdicts(best: dict) -> None:
    """PASS or MISS of this code on every target of issue 18 that the run measured."""
    for case, target in TARGETS.items():
        if case in best:
            row = best[case]["this"]
            value = row["cpu"] / row["factor"]
            print(f"{'PASS' if value <= target else 'MISS'} {case}: {value:.1f} factorisations (target ≤ {target:g})")
    if "cycle" in best and "small" in best:
        value = best["cycle"]["this"]["cpu"] / best["small"]["this"]["cpu"]
        print(f"{'PASS' if value <= CYCLE_TARGET else 'MISS'} cycle: {value:.2f} × its monotonic curve "
              f"(target ≤ {CYCLE_TARGET:g})")


if __name__ == "__main__":
    main()
