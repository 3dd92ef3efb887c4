"""Start-up of `layerjam run` beyond its solve, against `python -c "import numpy, scipy.linalg"` (issue 18).

Run: python benchmarks/bench_startup.py [--repeats R] [--ref main]. Each measurement is a fresh process whose CPU
time (user + system, interpreter start included) is read from its own resource usage at exit; for `layerjam run`
(examples/fea_n10.toml, `--no-figures` and with figures) the CPU time of the solve (`cli.solve_with_progress`) is
subtracted. Prints the best of R runs for this worktree's `src` and for a copy of `git archive <ref> src`, and
the ratio of each start-up to that of numpy and scipy.linalg; with figures, also the CPU time of re-solving the
drawn curve (`compare.refined`, called by `app.write_run`), which is part of the start-up measured.
OPENBLAS_NUM_THREADS etc. are 1 in every child. Every source runs once untimed first, so that its bytecode is
cached as in an installed package (PYTHONDONTWRITEBYTECODE, if set, is dropped in the children).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent
REPORT = "import json, resource; r = resource.getrusage(resource.RUSAGE_SELF); " \
         "print(json.dumps({'cpu': r.ru_utime + r.ru_stime, 'solve': SOLVE[0], 'refine': REFINE[0]}))"
BASELINE = "import numpy, scipy.linalg\nSOLVE, REFINE = [0.0], [0.0]\n" + REPORT
RUN = """import time
import layerjam.app as app
import layerjam.cli as cli
SOLVE, REFINE = [0.0], [0.0]
def timed(function, into):
    def run(*args, **kwargs):
        clock = time.process_time()
        try:
            return function(*args, **kwargs)
        finally:
            into[0] += time.process_time() - clock
    return run
cli.solve_with_progress = timed(cli.solve_with_progress, SOLVE)
app.refined = timed(app.refined, REFINE)
try:
    cli.cli.main(ARGS, standalone_mode=False)
finally:
""" + "    " + REPORT


def measure(code: str, src: Path | None) -> tuple[float, float]:
    """(CPU time (s) of a fresh interpreter running `code` less its solve, CPU time of its `refined`)."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", MPLBACKEND="Agg")
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # as installed: bytecode cached (numpy's and scipy's are, by pip)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    row = json.loads(out.stdout.strip().splitlines()[-1])
    return row["cpu"] - row["solve"], row["refine"]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--ref", default="main")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(HERE), "archive", args.ref, "src"], capture_output=True,
                                 check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        codes = {"this": HERE / "src", args.ref: Path(tmp) / "src"}
        case = str(HERE / "examples" / "fea_n10.toml")
        runs = {"numpy + scipy.linalg": (BASELINE, {None: None})}
        for label, extra in (("layerjam run --no-figures", ["--no-figures"]), ("layerjam run (figures)", [])):
            argv = ["run", case, "--out", str(Path(tmp) / "out"), *extra]
            runs[label] = (RUN.replace("ARGS", repr(argv)), codes)
        best: dict[tuple[str, str | None], tuple[float, float]] = {}
        for code, where in runs.values():  # untimed: writes each source's bytecode caches
            for src in where.values():
                measure(code, src)
        for _ in range(args.repeats):
            for label, (code, where) in runs.items():
                for name, src in where.items():
                    row = measure(code, src)
                    best[label, name] = min(best.get((label, name), (float("inf"), 0.0)), row)
        base = best["numpy + scipy.linalg", None][0]
        print(f"start-up CPU time (user + system, best of {args.repeats}; a run's solve subtracted)")
        print(f"{'numpy + scipy.linalg':<28s} {'':<6s} {base:6.3f} s")
        for (label, name), (seconds, refine) in best.items():
            if name is not None:
                print(f"{label:<28s} {name:<6s} {seconds:6.3f} s  {seconds / base:5.2f} × numpy + scipy.linalg" +
                      (f"  (of it {refine:.3f} s re-solving the drawn curve)" if refine else ""))


if __name__ == "__main__":
    main()
