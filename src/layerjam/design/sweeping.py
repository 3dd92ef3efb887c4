"""Design sweeps (`layerjam sweep`, `lj.sweep`): a grid or a Latin hypercube of case keys, the designer's
metrics per design, in parallel on local processes or a Dask cluster, resumable, with identical results
whichever way it runs.

Every design is `layerjam.design.params.apply(problem, values)` planned and solved as `layerjam run` plans and
solves a case (layerjam.planner: `model = "auto"` by default); where the plan is the continuum solver in small
geometry on a straight cantilever under a tip force, all its steps are evaluated at once by the solver's batch
path (`layerjam.cljm.batch`, equal to the solver to rounding). Units: N, mm, MPa.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import re
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..units import to_core
from . import params as P
from .ranking import pareto, rank
from .sweep_tasks import execute

DEFAULT_DENSITY = 1380.0  # kg/m³, rigid PVC sheets (the paper's experiment)
FAST_CHUNK, SLOW_CHUNK = 500, 4  # designs per task; fixed so that results never depend on the workers
_REQUIRE = re.compile(r"^\s*(?P<key>[A-Za-z_][\w]*)\s*(?P<op>>=|<=|==|>|<)\s*(?P<value>\S+)\s*$")
_OPS = {">=": np.greater_equal, "<=": np.less_equal, ">": np.greater, "<": np.less, "==": np.equal}


# -- what to vary ------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Axis:
    """One varied key: explicit `values` (a list or a grid range) and, for Latin hypercube sampling, the
    interval [low, high], log-spaced if `log`."""

    key: str
    values: tuple
    low: float
    high: float
    log: bool = False
    listed: bool = False


def parse_vary(text: str) -> Axis:
    """'pressure=20kPa:90kPa:8' (a range of 8), 'layers=5,10,20' (a list), 'friction=log:0.1:1:5' (log range)."""
    key, eq, spec = text.partition("=")
    key = key.strip()
    if not eq or not spec.strip():
        raise InputError("--vary", f"must be key=range or key=list such as pressure=20kPa:90kPa:8, got {text!r}")
    P.check_key(key, "--vary")
    dim = P.KEYS[key][1]
    spec = spec.strip()

    def number(v: str) -> float:
        where = f"--vary {key}"
        if dim:
            return to_core(v.strip(), dim, where)
        try:
            value = float(v)
        except ValueError:
            raise InputError(where, f"must be a number, got {v!r}") from None
        if not math.isfinite(value):
            raise InputError(where, f"must be finite, got {v!r}")
        return value

    if ":" in spec:
        parts = spec.split(":")
        log = parts[0].strip() == "log"
        parts = parts[1:] if log else parts
        if len(parts) != 3:
            raise InputError(f"--vary {key}", f"a range is low:high:count or log:low:high:count, got {spec!r}")
        low, high = number(parts[0]), number(parts[1])
        try:
            count = int(parts[2])
        except ValueError:
            raise InputError(f"--vary {key}", f"the count of a range must be an integer, got {parts[2]!r}") from None
        if count < 1 or (count > 1 and low == high):
            raise InputError(f"--vary {key}", f"needs count ≥ 1 and low ≠ high, got {spec!r}")
        if log and (low <= 0 or high <= 0):
            raise InputError(f"--vary {key}", f"a log range needs positive ends, got {spec!r}")
        grid = np.geomspace(low, high, count) if log else np.linspace(low, high, count)
        if key == "layers":
            grid = np.unique(np.round(grid)).astype(int)
        return Axis(key, tuple(v.item() for v in grid), min(low, high), max(low, high), log)
    values = tuple(number(v) for v in spec.split(",") if v.strip())
    if not values:
        raise InputError(f"--vary {key}", f"lists no values: {spec!r}")
    if key == "layers":
        values = tuple(int(v) if float(v).is_integer() else v for v in values)
    return Axis(key, values, min(values), max(values), listed=True)


def designs(axes: list[Axis], samples: int | None = None, seed: int = 0) -> list[dict]:
    """The grid of all combinations of the axes' values, or `samples` Latin hypercube points (listed axes
    draw from their values; ranges uniformly, or log-uniformly, between their ends; layers rounded)."""
    if len({a.key for a in axes}) != len(axes):
        raise InputError("--vary", "varies a key twice; give each key once")
    if samples is None:
        return [dict(zip([a.key for a in axes], combo, strict=True))
                for combo in itertools.product(*(a.values for a in axes))]
    if samples < 1:
        raise InputError("--samples", f"must be ≥ 1, got {samples}")
    from scipy.stats import qmc

    unit = qmc.LatinHypercube(d=len(axes), seed=seed).random(samples)
    out = []
    for row in unit:
        design = {}
        for a, u in zip(axes, row, strict=True):
            if a.listed:
                value = a.values[min(int(u * len(a.values)), len(a.values) - 1)]
            elif a.log:
                value = float(math.exp(math.log(a.low) + u * (math.log(a.high) - math.log(a.low))))
            else:
                value = float(a.low + u * (a.high - a.low))
            design[a.key] = int(round(value)) if a.key == "layers" else value
        out.append(design)
    return out


def parse_require(texts) -> list[tuple[str, str, float]]:
    """['stiffness_range>=50'] -> [('stiffness_range', '>=', 50.0)]."""
    out = []
    for text in texts:
        match = _REQUIRE.match(text)
        if match is None:
            raise InputError("--require", f"must be metric>=value (or <=, >, <, ==), got {text!r}")
        try:
            value = float(match["value"])
        except ValueError:
            raise InputError("--require", f"the value must be a number, got {match['value']!r}") from None
        out.append((match["key"], match["op"], value))
    return out


# -- the sweep ----------------------------------------------------------------------------------------------
def sweep(problem, vary, model: str | None = None, options=None, samples: int | None = None, seed: int = 0,
          require=(), workers: int | None = None, scheduler: str | None = None, resume: bool = False,
          out=None, at_deflection: float | None = None, density: float = DEFAULT_DENSITY,
          progress: bool = False, figures: bool = True):
    """Solve every design and return a pandas DataFrame, one row per design (sorted by design number).

    `vary`: {key: spec text, list of values or Axis} (see `parse_vary`); `samples`: Latin hypercube size
    instead of the grid (seeded by `seed`); `model`: "auto" (default) or a model or variant spec, and `options`
    a mapping of [solver] keys, both planned per design as `layerjam run` plans a case (layerjam.planner);
    `require`: ['stiffness_range>=50', ...] marks `meets` and ranks `best.csv`;
    `workers`: local processes (default the CPU count; 1 = serial); `scheduler`: 'tcp://HOST:PORT' of a Dask
    scheduler, or 'local' for a Dask LocalCluster of `workers` processes; `out`: a folder for designs.csv
    (designs.parquet with pyarrow), best.csv and the charts, written atomically, with the finished designs
    kept in the sibling folder `.NAME.sweep-state` until the sweep completes (`resume` continues from it);
    `at_deflection` (mm): report the load at that deflection; `density` (kg/m³, default PVC) for the mass.
    """
    import pandas as pd

    from ..cljm.batch import applies
    from ..planner import plan, solve_plan

    axes = [v if isinstance(v, Axis) else parse_vary(f"{k}={_spec_text(v)}") for k, v in dict(vary).items()]
    if not axes:
        raise InputError("--vary", "give at least one key to vary, such as pressure=20kPa:90kPa:8")
    requirements = parse_require(require)
    spec = model or "auto"
    solver = dict(options or {})
    if problem.is_monotonic and "energy" not in solver and spec.partition(":")[0] == "cljm":
        solver["energy"] = False  # the sweep needs no friction work on a monotonic path
    base = dataclasses.replace(problem, stations=())
    planned = plan(base, spec, solver)  # the base design's plan: a bad model or key fails here, once
    label = planned.label if spec != "auto" else f"auto (the base design: {planned.label})"
    todo = designs(axes, samples, seed)
    state = _State(out, _fingerprint(base, spec, solver, todo, at_deflection, density)) if out else None
    done = state.load(resume) if state else {}
    pending = [(i, d) for i, d in enumerate(todo) if i not in done]
    fast = applies(base, planned.model, planned.options)  # the chunk size; each design is planned again
    size = FAST_CHUNK if fast else SLOW_CHUNK
    chunks = [pending[k:k + size] for k in range(0, len(pending), size)]
    landed = {repr(planned.options): solve_plan(planned).load_factor} if fast and chunks else {}
    payloads = [(base, spec, solver, at_deflection, density, landed, c) for c in chunks]
    started = time.perf_counter()
    bar = _bar(len(todo), len(done), progress)
    try:
        for rows in execute(payloads, workers, scheduler):
            if state:
                state.append(rows)
            for r in rows:
                done[r["design"]] = r
            bar.update(len(rows))
    finally:
        bar.close()
    elapsed = time.perf_counter() - started
    table = pd.DataFrame([done[i] for i in range(len(todo))])
    table["options"] = json.dumps(solver, sort_keys=True, default=str)
    if requirements:
        table = _mark(table, requirements)
    table.attrs.update(time_s=elapsed, designs=len(todo), solved=len(pending), fast=fast, model=label)
    if out is not None:
        _write(table, Path(out), requirements, [a.key for a in axes], figures)
        state.clear()
    return table


def _spec_text(v) -> str:
    if isinstance(v, str):
        return v
    return ",".join(repr(float(x)) if not isinstance(x, int | np.integer) else str(int(x)) for x in v)


def _fingerprint(problem, name, options, todo, at_deflection, density) -> str:
    text = json.dumps([repr(problem), name, repr(options), todo, at_deflection, density], default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


class _State:
    """Finished designs of an unfinished sweep: `.NAME.sweep-state/rows.jsonl` beside the output folder."""

    def __init__(self, out, fingerprint: str):
        from ..files import check_target

        target = check_target(out)
        self.folder = target.parent / f".{target.name}.sweep-state"
        self.fingerprint = fingerprint

    def load(self, resume: bool) -> dict:
        rows_file, meta = self.folder / "rows.jsonl", self.folder / "sweep.json"
        done = {}
        if resume and meta.exists():
            if json.loads(meta.read_text()).get("fingerprint") != self.fingerprint:
                raise InputError("--resume", f"the unfinished sweep in {str(self.folder)!r} is a different sweep "
                                 "(case, --vary, model or options changed); run without --resume to start over")
            if rows_file.exists():
                for line in rows_file.read_text(encoding="utf-8").splitlines():
                    try:
                        row = json.loads(line)
                    except json.JSONDecodeError:
                        continue  # a line cut by the interruption: that design runs again
                    done[row["design"]] = row
        else:
            shutil.rmtree(self.folder, ignore_errors=True)
        self.folder.mkdir(parents=True, exist_ok=True)
        meta.write_text(json.dumps({"fingerprint": self.fingerprint}), encoding="utf-8")
        return done

    def append(self, rows) -> None:
        with (self.folder / "rows.jsonl").open("a", encoding="utf-8") as handle:
            for r in rows:
                handle.write(json.dumps({k: _plain(v) for k, v in r.items()}) + "\n")
            handle.flush()
            os.fsync(handle.fileno())

    def clear(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def _plain(v):
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    return v


def _bar(total: int, initial: int, show: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="design", desc="sweep", file=sys.stderr,
                disable=None if show else True, leave=False)


def _mark(table, requirements):
    meets = np.ones(len(table), dtype=bool)
    for key, op, value in requirements:
        if key not in table.columns:
            raise InputError("--require", f"{key!r} is not a column of the designs (columns: "
                             f"{', '.join(c for c in table.columns if c not in ('model', 'options'))})")
        meets &= _OPS[op](table[key].to_numpy(dtype=float), value)
    table["meets"] = meets
    return table


def write_table(table, path: Path) -> None:
    """`table` as CSV, numbers at 10 significant digits and round-off zeros written as 0 (`export.tidy`)."""
    from ..export import tidy

    out = table.copy()
    for c in out.columns:
        if out[c].dtype.kind == "f":
            out[c] = tidy(out[c].to_numpy())
    out.to_csv(path, index=False, float_format="%.10g")


def _write(table, out: Path, requirements, keys, figures: bool) -> None:
    from ..files import atomic_directory

    with atomic_directory(out) as work:
        write_table(table, work / "designs.csv")
        try:
            table.to_parquet(work / "designs.parquet", index=False)
        except ImportError:
            pass
        if requirements:
            best = table[table["meets"]].copy()
            best["pareto"] = pareto(best) if len(best) else []
            write_table(rank(best), work / "best.csv")
        if figures:
            from .charts import sweep_charts

            sweep_charts(table, keys, work)
