"""Benchmarks of layerjam fit and sweep, printed side by side (run with OPENBLAS_NUM_THREADS=1).

- a two-parameter fit (E, μ) of the paper's FEA case (n = 10, to 4.6 N) with the finite-n continuum variant and
  with `layers` (n = 25 for the layer-wise fit), data from the other model with 1 % noise;
- a sweep of 10⁴ designs (finite-n continuum, small geometry, curve to the case's load): designs per minute with
  1 and 2 local worker processes.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

import layerjam as lj
from layerjam.design.data import from_arrays
from layerjam.design.fitting import fit


def synthetic(beam, loads, model, seed=1):
    top = float(loads.max())
    problem = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0, -top)),
                         profile_load_factors=tuple(loads / top))
    r = lj.solve(problem, "layers") if model == "layers" else lj.solve(problem, "cljm", _finite_n())
    d = np.array([r.tip_deflection[np.flatnonzero(r.load_factor == a)[0]] for a in loads / top])
    return d * (1 + 0.01 * np.random.default_rng(seed).standard_normal(d.size))


def _finite_n():
    from layerjam.cljm import CljmOptions

    return CljmOptions(formulation="consistent", discrete_layers=True, geometry="small")


def bench_fit():
    rows = []
    for n, data_model, fit_model in ((10, "layers", "cljm:consistent+discrete_layers=true+geometry=small"),
                                     (25, "cljm", "layers")):
        beam = lj.Beam(length=40, width=20, height=5, layers=n, youngs_modulus=300, friction=0.5)
        loads = np.linspace(0.2, 4.6, 23)
        d = synthetic(beam, loads, data_model)
        start = lj.Problem(beam=dataclasses.replace(beam, youngs_modulus=400, friction=0.7), pressure=0.1,
                           loads=lj.Loads(tip_force=(0, -4)))
        t = time.perf_counter()
        res = fit(start, from_arrays(loads, d), model=fit_model)
        elapsed = time.perf_counter() - t
        e, mu = res.parameters["youngs_modulus"]["value"], res.parameters["friction"]["value"]
        rows.append((fit_model, n, elapsed, res.evaluations, e, mu))
    print(f"{'fit model':<52} {'n':>3} {'time s':>8} {'evals':>6} {'E MPa':>8} {'mu':>7}")
    for model, n, t, ev, e, mu in rows:
        print(f"{model:<52} {n:>3} {t:>8.3f} {ev:>6} {e:>8.2f} {mu:>7.4f}")


def bench_sweep(count=10_000):
    problem = lj.Problem(beam=lj.Beam(length=40, width=20, height=5, layers=10, youngs_modulus=300,
                                      friction=0.5), pressure=0.1, loads=lj.Loads(tip_force=(0, -4)))
    side = int(round(count ** 0.5))
    vary = {"pressure": f"20kPa:90kPa:{side}", "height": f"2mm:8mm:{count // side}"}
    out = {}
    for workers in (1, 2):
        t = time.perf_counter()
        table = lj.sweep(problem, vary, workers=workers)
        out[workers] = (len(table), time.perf_counter() - t, table)
    base = out[1][2]
    print(f"{'sweep workers':<14} {'designs':>8} {'time s':>8} {'designs/min':>12} {'speed-up':>9} {'same table':>11}")
    for w, (n, t, table) in out.items():
        same = table.equals(base)
        print(f"{w:<14} {n:>8} {t:>8.2f} {n / t * 60:>12.3g} {out[1][1] / t:>9.2f} {str(same):>11}")


if __name__ == "__main__":
    bench_fit()
    bench_sweep()
