"""Regenerate the large-deflection CalculiX curves of this folder (see README.md): python make.py [case ...].

Each run writes <case>.csv (every converged increment, including those before ccx stopped) and appends the
run's outcome to <case>.log. ccx stopping early is an outcome, not an error: the curve up to there is kept.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import layerjam as lj
from layerjam.fea import FeaOptions, deck, parse, runner

HERE = Path(__file__).resolve().parent
CASES = {
    "paper_fea_n10": (lambda: lj.paper_fea(layers=10, tip_force=5.5), FeaOptions(mesh_size=2.0, geometry="large")),
    "paper_experiment": (lambda: lj.paper_experiment(tip_force=4.0), FeaOptions(mesh_size=2.0, geometry="large")),
    "paper_fea_n10_displacement": (lambda: lj.paper_fea(layers=10, tip_force=5.5),
                                   FeaOptions(mesh_size=2.0, geometry="large", control="displacement")),
    "paper_experiment_displacement": (lambda: lj.paper_experiment(tip_force=4.0),
                                      FeaOptions(mesh_size=2.0, geometry="large", control="displacement")),
}


def run(name: str) -> None:
    make, options = CASES[name]
    problem = make()
    d = deck.write(problem, options)
    folder = Path(tempfile.mkdtemp(prefix="layerjam-large-"))
    (folder / "job.inp").write_text(d.text)
    start = time.monotonic()
    done = subprocess.run([runner.find_ccx(), "-i", "job"], cwd=folder, capture_output=True, text=True,
                          env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin:/usr/local/bin"})
    seconds = time.monotonic() - start
    parsed = parse.parse((folder / "job.dat").read_text(errors="replace"), d)
    load = parsed.load_factor * abs(problem.loads.tip_force[1])
    share = parsed.slip_fraction.mean(axis=1) if parsed.slip_fraction.size else np.zeros(len(load))
    table = np.column_stack([load, -parsed.tip_dy, parsed.tip_dx, parsed.tip_dy, parsed.friction_ratio, share,
                             parsed.theta[:, -1]])
    header = "load_N,deflection_mm,tip_dx_mm,tip_dy_mm,friction_ratio,slipping_share,tip_angle_rad"
    np.savetxt(HERE / f"{name}.csv", table, delimiter=",", header=header, comments="", fmt="%.6g")
    errors = [line.strip() for line in done.stdout.splitlines() if "*ERROR" in line]
    with open(HERE / f"{name}.log", "a") as log:
        log.write(f"{time.strftime('%Y-%m-%d %H:%M')} {name}: options {options}\n  reached {load[-1]:.4g} N of "
                  f"{abs(problem.loads.tip_force[1]):g} N in {len(load) - 1} increments, {seconds:.0f} s; exit "
                  f"{done.returncode}; {' | '.join(errors) or 'no error'}\n")
    print(name, f"reached {load[-1]:.4g} N", errors, folder)


if __name__ == "__main__":
    for case in sys.argv[1:] or list(CASES):
        run(case)
