"""Speed of the analytical peer models: the classic bounds and Caruso's sequential slip on Caruso's strip in
three-point bending (n = 20) and on the paper's experiment cantilever, beside the CLJM (small geometry).

Run: python benchmarks/bench_peers.py   (median wall-clock time per curve; target: milliseconds)
"""

from __future__ import annotations

import statistics
import time

import layerjam as lj
from layerjam import models
from layerjam.validate_cases import caruso_case

TARGET_S = 0.010


def median_time(fn, repeat: int = 25) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    cases = (("Caruso strip, three-point, n = 20", caruso_case().problem),
             ("experiment cantilever, n = 20", lj.paper_experiment(4.0)))
    for label, problem in cases:
        for model in ("classic", "sequential"):
            t = median_time(lambda m=model, p=problem: lj.solve(p, m))
            print(f"{label}: {model}: {1e3 * t:.2f} ms per curve (target < {1e3 * TARGET_S:.0f} ms, "
                  f"ratio {t / TARGET_S:.2f})")
    cljm = models.get("cljm")
    problem = lj.paper_experiment(4.0)
    t = median_time(lambda: cljm.solve(problem, cljm.options_type(geometry="small")), repeat=5)
    print(f"experiment cantilever, n = 20: cljm (small geometry), for scale: {1e3 * t:.1f} ms per curve")


if __name__ == "__main__":
    main()
