"""Speed of the continuum model: one large-deformation curve of the experiment case (and what it costs in steps
and evaluations), the section law's throughput, the cost of thin layers, the consistent formulations beside the
paper's, and two-support beams.

The default curve of the experiment case (`lj.solve(paper_experiment(4), "cljm")`, planned: finite-n, large
geometry, curvature contact law) is printed as a multiple of one banded factorisation of the layer-wise system
(scipy cholesky_banded, 10 800 unknowns, half-bandwidth 28) measured in the same run (issue 18: ≤ 2×).
Run: python benchmarks/bench_cljm.py   (prints medians and ratios measured side by side in one run; one BLAS
thread)
"""

from __future__ import annotations

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import layerjam as lj  # noqa: E402
from layerjam import Beam, Clamped, Loads, Problem, ThreePointBending, paper_experiment, paper_fea  # noqa: E402
from layerjam.cljm import CljmOptions, solve  # noqa: E402
from layerjam.cljm.section import SectionLaw  # noqa: E402

TARGET_CURVE_S = 0.020
TARGET_LARGE_CURVE_S = 0.005  # issue 11, Speed: the paper's large-geometry curve of the experiment case
TARGET_POINTS_PER_S = 1e7
TARGET_DEFAULT_CURVE = 2.0  # issue 18: the default finite-n large curve, in banded factorisations
FACTOR_DOFS, FACTOR_KD = 10_800, 28  # the layer-wise system of the FEA case, n = 25, 400 elements


def cpu_time(fn, repeat: int = 20) -> float:
    """The least CPU time of `repeat` calls, s: on a shared machine less noisy than the wall clock."""
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return min(times)


def median_time(fn, repeat: int = 15) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def factorisation_cpu() -> float:
    """Median CPU time (s) of one scipy banded Cholesky of FACTOR_DOFS unknowns and half-bandwidth FACTOR_KD, as
    benchmarks/bench_layers.py measures it."""
    from bench_layers import factorisation_cpu as banded

    return banded(FACTOR_DOFS, FACTOR_KD)


def default_curve() -> None:
    """The experiment case as `lj.solve` plans it (finite-n, large geometry, curvature law), CPU time as a multiple
    of one banded factorisation measured just before and after it."""
    problem = paper_experiment(4.0)
    factor = factorisation_cpu()
    times = []
    lj.solve(problem, "cljm")  # warm-up: imports, compiled kernels
    for _ in range(15):
        start = time.process_time()
        result = lj.solve(problem, "cljm")
        times.append(time.process_time() - start)
    factor = min(factor, factorisation_cpu())
    curve = float(statistics.median(times))
    info = result.info
    print(f"experiment case to 4 N as lj.solve plans it ({result.label}, geometry {result.info['plan']['geometry']}"
          f"): {1e3 * curve:.1f} ms CPU = {curve / factor:.1f} banded factorisations of {FACTOR_DOFS} "
          f"unknowns, half-bandwidth {FACTOR_KD} ({1e3 * factor:.2f} ms; target ≤ {TARGET_DEFAULT_CURVE:g}, ratio "
          f"{curve / factor / TARGET_DEFAULT_CURVE:.2f}); {info['accepted_steps']} steps, {info['evaluations']} "
          f"section-law evaluations, {result.extras.get('pressure_evaluations', 0)} of the contact limits, "
          f"{info['newton_steps']} Newton steps")


def main() -> None:
    default_curve()
    problem = paper_experiment(4.0)
    curve = median_time(lambda: solve(problem, CljmOptions(sections=401)))
    print(f"experiment case, geometry large, 401 sections: {1e3 * curve:.1f} ms per curve "
          f"(target < {1e3 * TARGET_CURVE_S:.0f} ms, ratio {curve / TARGET_CURVE_S:.2f})")

    paper = {g: median_time(lambda g=g: solve(problem, CljmOptions(formulation="paper", geometry=g)), repeat=20)
             for g in ("large", "small")}
    cpu = cpu_time(lambda: solve(problem, CljmOptions(formulation="paper", geometry="large")))
    print(f"experiment case to 4 N, paper: geometry large {1e3 * paper['large']:.2f} ms per curve (target < "
          f"{1e3 * TARGET_LARGE_CURVE_S:.0f} ms, ratio {paper['large'] / TARGET_LARGE_CURVE_S:.2f}; "
          f"CPU {1e3 * cpu:.2f} ms), geometry small {1e3 * paper['small']:.2f} ms "
          f"(large/small {paper['large'] / paper['small']:.2f})")

    # issue 11, Speed: what a curve costs, in steps, section-law evaluations and Newton steps of the shape
    for label, options in (("finite_n", CljmOptions(sections=401)), ("paper", CljmOptions(formulation="paper"))):
        info = solve(problem, options).info
        print(f"experiment case to 4 N, {label:8s}, geometry large: {info['accepted_steps']} steps "
              f"({info['trial_steps']} trials), {info['evaluations']} section-law evaluations, "
              f"{info['newton_steps']} Newton steps per curve")

    law = SectionLaw(20, 5, 20, 0.55, 0.06)
    q = np.linspace(-4, 4, 401)[:, None]
    y = np.linspace(-2.5, 2.5, 2001)[None, :]
    per_call = median_time(lambda: law.shear_stress(q, y), repeat=7)
    rate = q.size * y.size / per_call
    print(f"section law τ(Q, y): {rate:.3g} points/s (target > {TARGET_POINTS_PER_S:.0e}, "
          f"ratio {rate / TARGET_POINTS_PER_S:.2f})")

    thin = {n: median_time(lambda n=n: solve(paper_fea(n, 5.0)), repeat=5) for n in (10, 1000)}
    print(f"FEA case to 5 N, n = 10: {1e3 * thin[10]:.1f} ms; n = 1000: {1e3 * thin[1000]:.1f} ms "
          f"(ratio {thin[1000] / thin[10]:.2f})")

    fea = paper_fea(25, 4.5)
    times = {}
    for label, options in (("paper", {}), ("consistent", {"formulation": "consistent"}),
                           ("finite-n", {"formulation": "consistent", "discrete_layers": True})):
        for geometry in ("small", "large"):
            opts = CljmOptions(geometry=geometry, **options)
            times[label, geometry] = median_time(lambda o=opts: solve(fea, o), repeat=7)
    for (label, geometry), value in times.items():
        ratio = value / times["paper", geometry]
        print(f"FEA case n = 25 to 4.5 N, {geometry:5s} {label:10s}: {1e3 * value:6.1f} ms "
              f"(ratio to paper {ratio:.2f})")
    cycle = paper_fea(25, 4.0, path=(0, 1, 0, -1, 0, 1))
    for label, options in (("paper", {}), ("consistent", {"formulation": "consistent"}),
                           ("finite-n", {"formulation": "consistent", "discrete_layers": True})):
        opts = CljmOptions(geometry="small", **options)
        value = median_time(lambda o=opts: solve(cycle, o), repeat=5)
        print(f"load cycle 0→1→0→−1→0→1 with energy, {label:10s}: {1e3 * value:6.1f} ms")

    beam = Beam(length=100.0, width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.5)
    supports = {"three-point, 80 mm span, 10 mm overhangs": (ThreePointBending(span=80.0), Loads(force=-12.0)),
                "clamped, uniform load": (Clamped(span=80.0), Loads(distributed=(0.0, -0.2)))}
    for label, (support, loads) in supports.items():
        bending = Problem(beam=beam, pressure=0.1, loads=loads, support=support)
        for name, options in (("paper", {}), ("consistent", {"formulation": "consistent"}),
                              ("finite-n", {"formulation": "consistent", "discrete_layers": True})):
            opts = CljmOptions(geometry="small", **options)
            value = median_time(lambda o=opts, p=bending: solve(p, o), repeat=5)
            print(f"{label}, small, {name:10s}: {1e3 * value:6.1f} ms")


if __name__ == "__main__":
    main()
