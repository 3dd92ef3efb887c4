"""Speed of `layerjam demo`, before/after-style in one run: the CSV writer (whole columns at once against the
earlier one number at a time), the refined curves (wide steps split in one re-solve against the earlier halving,
one re-solve a round) on the demo's FEA case, n = 25, and the whole demo.

Run: OPENBLAS_NUM_THREADS=1 python benchmarks/bench_demo.py   (wall-clock seconds; target: the demo < 20 s)
"""

from __future__ import annotations

import csv
import dataclasses
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from layerjam import compare, demo, export, levels, models
from layerjam.cases import paper_fea
from layerjam.planner import finish

TARGET_S = 20.0


def _rows_one_at_a_time(path: Path, header, columns) -> None:
    """The earlier CSV writer: each number formatted alone in Python."""
    def cell(value):
        if isinstance(value, int | np.integer):
            return str(int(value))
        value = float(value)
        return "" if math.isnan(value) else f"{value:.10g}"

    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in zip(*columns, strict=True):
            writer.writerow([cell(v) for v in row])


def _halving(result, tolerance=compare.CHORD_TOLERANCE, rounds=8):
    """The earlier `refined`: every wide step halved, one re-solve a round. Returns (curve, re-solves)."""
    name, options = result.info["solver"]
    problem = dataclasses.replace(result.problem, stations=())
    current, solves = result, 0
    for _ in range(rounds):
        d, lf = current.deflection, current.load_factor
        wide = np.flatnonzero(np.abs(np.diff(d)) > tolerance * max(float(np.max(np.abs(d))), 1e-300))
        if not wide.size:
            break
        problem = levels.with_levels(problem, 0.5 * (lf[wide] + lf[wide + 1]))
        current, solves = models.get(name).solve(problem, options), solves + 1
    return current, solves


def _timed(function, *args):
    start = time.perf_counter()
    out = function(*args)
    return time.perf_counter() - start, out


def main() -> None:
    loads = demo.FEA_LOADS
    problem = paper_fea(25, loads[-1], stations=(1.0, 10.0, 30.0),
                        profile_load_factors=tuple(f / loads[-1] for f in loads))
    results = [finish(m.solve(problem, o), m.name, o) for _, m, o in demo._variants()]
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        before = after = 0.0
        for k, r in enumerate(results):
            names = [n for n in export.FIELD_UNITS if n in r.fields]
            columns = [np.repeat(np.arange(r.steps), len(r.s)), np.repeat(r.load_factor, len(r.s)),
                       np.tile(r.s, r.steps)] + [np.asarray(r.fields[n]).ravel() for n in names]
            before += _timed(_rows_one_at_a_time, folder / f"{k}_old.csv", names, columns)[0]
            after += _timed(export._write_csv, folder / f"{k}_new.csv", names, columns)[0]
            assert (folder / f"{k}_old.csv").read_bytes() == (folder / f"{k}_new.csv").read_bytes()
        print(f"fields.csv of the FEA case, n = 25 (9 models): one number at a time {before:.2f} s, whole columns "
              f"{after:.2f} s (x{before / after:.1f}), same bytes")
    before = after = 0.0
    halved = 0
    counted = []
    real = models.get

    def counting(name):
        counted.append(name)
        return real(name)

    for r in results:
        t, (_, solves) = _timed(_halving, r)
        before, halved = before + t, halved + solves
        models.get = counting
        try:
            after += _timed(compare.refined, r)[0]
        finally:
            models.get = real
    split = len(counted)
    print(f"refined curves of the FEA case, n = 25: halving {before:.2f} s ({halved} re-solves), split "
          f"{after:.2f} s ({split} re-solves) (x{before / after:.1f})")

    with tempfile.TemporaryDirectory() as folder:
        wall = _timed(demo.run_demo, Path(folder) / "demo")[0]
    print(f"the whole demo: {wall:.1f} s (target < {TARGET_S:.0f} s)")


if __name__ == "__main__":
    main()
