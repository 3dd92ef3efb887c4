"""Speed of the curvature contact law in the continuum model (issue 10: no more than 3× the vacuum law's time):
the finite-n and continuum formulations, FEA case n = 10 to 5.5 N and the experiment case to 3 N, both geometries.

Run: python benchmarks/bench_contact.py   (vacuum and curvature timed alternately in one run, best of `REPEAT`;
the curvature law with the compiled fixed point of the extra `fast` (cljm/fast_contact.py) when numba is installed,
and its numpy path beside it; also the curvature law's evaluations of the limits, `extras["pressure_evaluations"]`,
and the section responses)
"""

from __future__ import annotations

import time

from layerjam import paper_experiment, paper_fea
from layerjam.cljm import CljmOptions, fast_contact, solve

TARGET_RATIO = 3.0
REPEAT = 7


def best_of_pair(first, second, repeat: int = REPEAT) -> tuple[float, float]:
    """Best times (s) of two callables run alternately, so that both see the same machine load."""
    first(), second()  # warm-up
    times = ([], [])
    for _ in range(repeat):
        for fn, out in zip((first, second), times, strict=True):
            start = time.perf_counter()
            fn()
            out.append(time.perf_counter() - start)
    return min(times[0]), min(times[1])


def numpy_path(case, options):
    """`solve` with the numpy path of the curvature law's fixed point (no compiled kernel)."""
    kernel, fast_contact.kernel = fast_contact.kernel, lambda: None
    try:
        return solve(case, options)
    finally:
        fast_contact.kernel = kernel


def main() -> None:
    compiled = fast_contact.kernel() is not None
    print(f"curvature law: {'compiled fixed point (numba)' if compiled else 'numpy path (numba not installed)'}")
    for name, case in (("FEA n = 10 to 5.5 N", paper_fea(10, 5.5)), ("experiment to 3 N", paper_experiment(3.0))):
        for formulation in ("finite_n", "continuum"):
            for geometry in ("small", "large"):
                opts = {law: CljmOptions(formulation=formulation, geometry=geometry, contact_pressure=law)
                        for law in ("vacuum", "curvature")}
                vacuum, curved = best_of_pair(lambda o=opts["vacuum"], c=case: solve(c, o),
                                              lambda o=opts["curvature"], c=case: solve(c, o))
                result = solve(case, opts["curvature"])
                line = (f"{name}, {formulation:9s}, {geometry:5s}: vacuum {1e3 * vacuum:6.1f} ms, curvature "
                        f"{1e3 * curved:6.1f} ms (ratio {curved / vacuum:.2f}, target ≤ {TARGET_RATIO:g})")
                if compiled:
                    _, plain = best_of_pair(lambda o=opts["vacuum"], c=case: solve(c, o),
                                            lambda o=opts["curvature"], c=case: numpy_path(c, o), repeat=3)
                    line += f"; numpy path {1e3 * plain:6.1f} ms (ratio {plain / vacuum:.2f})"
                print(f"{line}; {result.extras['pressure_evaluations']} evaluations of the limits in "
                      f"{result.info['evaluations']} responses", flush=True)


if __name__ == "__main__":
    main()
