"""Speed of the layer-wise model in large geometry.

First Caruso et al.'s strip as the explorer solves it (issue 19: an update in ≤ 0.2 s for the default model):
`lj.solve(load_case("examples/three_point_caruso.toml").problem)`, model "auto" (layers, large geometry on rollers,
curvature law, 200 elements, 50 steps), for this worktree's `src` and for `git archive <ref> src` side by side in
one run (fresh subprocesses, alternating, best CPU time of `--repeats`, one BLAS thread), each also as a multiple
of one scipy banded Cholesky of its system's size measured in the same process (bench_layers.factorisation_cpu).

Then (unless --auto-only) the paper's FEA case, n = 25 sheets, 400 elements, 0 → 5.5 N: both contact laws side by
side, in large geometry (issue 10's target: under 5 s per monotonic curve) and in small geometry; then on two
rollers (Caruso's strips to 8.1 N, 200 elements, 18 steps), small and large geometry side by side: the wall and CPU
time of a monotonic curve, the solver's counters, the ratio to the 5 s target and of the curvature law's time to
the vacuum law's (best of `REPEATS` runs in this process).

Run: python benchmarks/bench_large.py [--repeats R] [--ref main] [--auto-only].
"""

from __future__ import annotations

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent.parent
CARUSO = HERE / "examples" / "three_point_caruso.toml"
TARGET_S = 5.0
AUTO_TARGET_S = 0.2  # issue 19: an explorer update for the default model
REPEATS = 2


def auto_child() -> None:
    """Solve Caruso's strip with model "auto" (after a warm-up run) and print its timings and counters as JSON."""
    import layerjam as lj
    from bench_layers import factorisation_cpu
    from layerjam.config import load_case

    problem = load_case(CARUSO).problem
    lj.solve(problem)  # warm-up: imports, caches, compiled kernels
    clock = time.process_time()
    result = lj.solve(problem)
    cpu = time.process_time() - clock
    info = result.info
    print(json.dumps({"cpu": cpu, "factor": factorisation_cpu(info["dofs"], info["half_bandwidth"]),
                      "solver": result.model, "geometry": info["options"]["geometry"],
                      "contact": info["options"]["contact_pressure"], "iterations": info["newton_iterations"],
                      "factorisations": info["factorisations"], "model": info.get("model_iterations", 0),
                      "deflection": float(result.deflection[-1])}))


def caruso_auto(ref: str, repeats: int) -> None:
    """Caruso's strip under model "auto": this code and `ref` side by side (fresh subprocesses, best CPU time)."""
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(HERE), "archive", ref, "src"], capture_output=True,
                                 check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        best: dict[str, dict] = {}
        for _ in range(repeats):
            for code, src in (("this", HERE / "src"), (ref, Path(tmp) / "src")):
                env = dict(os.environ, PYTHONPATH=f"{src}{os.pathsep}{HERE / 'benchmarks'}", MPLBACKEND="Agg")
                out = subprocess.run([sys.executable, __file__, "--auto-child"], env=env, capture_output=True,
                                     text=True, check=True)
                row = json.loads(out.stdout.strip().splitlines()[-1])
                if code not in best or row["cpu"] < best[code]["cpu"]:
                    best[code] = row
    print(f"Caruso's strip, model auto, CPU time, one BLAS thread, best of {repeats} (target {AUTO_TARGET_S:g} s)")
    for code, row in best.items():
        print(f"{code:<6s} {row['solver']} {row['geometry']} {row['contact']}: {row['cpu']:6.3f} s CPU "
              f"({row['cpu'] / row['factor']:6.1f} × one factorisation of {1e3 * row['factor']:.2f} ms)  "
              f"{row['iterations']:4d} Newton iterations ({row['model']:4d} of the active-set model)  "
              f"{row['factorisations']:4d} factorisations  deflection {row['deflection']:.8f} mm")
    change = best["this"]["deflection"] / best[ref]["deflection"] - 1
    print(f"ratio this / {ref}: {best['this']['cpu'] / best[ref]['cpu']:5.2f}; deflection change {change:+.2e}; "
          f"{'PASS' if best['this']['cpu'] <= AUTO_TARGET_S else 'MISS'} ≤ {AUTO_TARGET_S:g} s")


def timed(problem, options):
    """(best wall time, best CPU time, result) of `REPEATS` runs, s."""
    import layerjam as lj

    wall, cpu, result = float("inf"), float("inf"), None
    for _ in range(REPEATS):
        started, clock = time.perf_counter(), time.process_time()
        result = lj.solve(problem, "layers", options)
        wall, cpu = min(wall, time.perf_counter() - started), min(cpu, time.process_time() - clock)
    return wall, cpu, result


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--auto-child", action="store_true")
    parser.add_argument("--auto-only", action="store_true")
    parser.add_argument("--repeats", type=int, default=REPEATS)
    parser.add_argument("--ref", default="main")
    args = parser.parse_args()
    if args.auto_child:
        auto_child()
        return
    caruso_auto(args.ref, args.repeats)
    if not args.auto_only:
        curves()


def curves() -> None:
    """The paper's FEA case and Caruso's strips in this process (the benchmark's original tables)."""
    from layerjam import cases
    from layerjam.layers import LayersOptions

    problem = cases.paper_fea(layers=25)
    print(f"layers model, paper FEA case, n = 25, 400 elements, 0 → 5.5 N (target {TARGET_S:g} s per curve, "
          f"best of {REPEATS})")
    for geometry, steps in (("small", 50), ("large", 50), ("large", 100)):
        times = {}
        for contact in ("vacuum", "curvature"):
            options = LayersOptions(geometry=geometry, contact_pressure=contact, elements=400, steps=steps)
            wall, cpu, result = timed(problem, options)
            times[contact] = wall
            info = result.info
            print(f"{geometry:>5s} geometry, {contact:>9s} contact, {steps:3d} steps: {wall:6.2f} s wall "
                  f"{cpu:6.2f} s CPU ({wall / TARGET_S:4.2f} × target)  {info['newton_iterations']:4d} Newton "
                  f"iterations ({info.get('model_iterations', 0):4d} of the active-set model)  "
                  f"{info['factorisations']:4d} factorisations  tip deflection "
                  f"{result.deflection[-1]:8.4f} mm")
        print(f"{'':>5s} {geometry} geometry, {steps} steps: curvature / vacuum = "
              f"{times['curvature'] / times['vacuum']:4.2f}")
    rollers()


def rollers() -> None:
    """Caruso's strips to 8.1 N: large over small geometry, per contact law."""
    from layerjam.config import load_case
    from layerjam.layers import LayersOptions

    case = load_case(CARUSO).problem
    problem = dataclasses.replace(case, path=(0.0, 0.9), profile_load_factors=())
    print("two rollers, Caruso's strips (n = 20), 0 → 8.1 N, 200 elements, 18 steps")
    for contact in ("vacuum", "curvature"):
        times = {}
        for geometry in ("small", "large"):
            options = LayersOptions(geometry=geometry, contact_pressure=contact, elements=200, steps=18)
            wall, cpu, result = timed(problem, options)
            times[geometry] = wall
            print(f"{geometry:>5s} geometry, {contact:>9s} contact: {wall:6.2f} s wall {cpu:6.2f} s CPU  "
                  f"{result.info['newton_iterations']:4d} Newton iterations  deflection {result.deflection[-1]:7.4f} "
                  "mm")
        print(f"      {contact}: large / small = {times['large'] / times['small']:4.2f}")


if __name__ == "__main__":
    main()
