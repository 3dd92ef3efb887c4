"""The tasks of a design sweep: a chunk of designs planned and solved in one call (`run_chunk`), run serially,
on local processes or on a Dask cluster (`execute`). Designs that the continuum solver's batch path covers are
evaluated a chunk at a time (`layerjam.cljm.batch.curves`), every other design by its own solve.

Chunks are cut by the sweep, independent of the workers, so every way of running gives the same rows.
Units: N, mm, MPa.
"""

from __future__ import annotations

import dataclasses
import math
import os

from ..errors import InputError, LayerjamError
from . import params as P
from .metrics import METRICS, metrics, result_row

#: chunks handed to each started local process at a time (`_local`)
QUEUED = 2
#: what a worker imports before its first task (optional ones that fail to import are skipped)
PRELOAD = ("cloudpickle", "layerjam.design.sweep_tasks", "layerjam.planner", "layerjam.cljm.solver",
           "layerjam.cljm.batch", "layerjam.layers.solver", "layerjam.classic", "layerjam.sequential")


def run_chunk(payload) -> list[dict]:
    """Rows of a chunk of designs: payload = (problem, model spec, [solver] keys, at_deflection, density, landed,
    [(design id, values), ...]) or its cloudpickle bytes; `landed` maps the repr of a plan's options to the load
    factors the continuum solver lands on with them (the same for every design the batch path covers). Every
    design is planned as `layerjam run` plans its case (layerjam.planner, with one memo per chunk) and solved by
    that plan; `trusted` and `model` say what the plan and its verdict are."""
    if isinstance(payload, bytes):
        import cloudpickle

        payload = cloudpickle.loads(payload)
    problem, spec, solver, at_deflection, density, landed, chunk = payload
    from ..cljm.batch import applies
    from ..planner import plan, solve_plan

    rows, batched, steps, memo = [], {}, dict(landed), {}
    for design_id, values in chunk:
        row = {"design": design_id, **{P.column(k): v for k, v in values.items()}}
        rows.append(row)
        try:
            trial = P.apply(problem, values)
            planned = plan(trial, spec, solver, memo)
            if applies(trial, planned.model, planned.options):
                key = repr(planned.options)
                if key not in steps:  # the landed load factors: the same for every design of this kind
                    steps[key] = solve_plan(dataclasses.replace(planned, problem=problem)).load_factor
                batched.setdefault(key, []).append((row, trial, planned))
                continue
            result = solve_plan(planned)
            row.update(result_row(result, trial, at_deflection, density))
            _done(row, planned, bool(result.trusted))
        except LayerjamError as exc:
            _failed(row, exc)
    for key, group in batched.items():
        _batch(group, steps[key], at_deflection, density)
    return rows


def _batch(group, load_factors, at_deflection, density) -> None:
    """Fill the rows of `group` [(row, problem, plan)], planned without error, from one batch of curves."""
    from ..cljm.batch import curves

    measured = curves([(trial, planned.options) for _, trial, planned in group], load_factors)
    for (row, trial, planned), m in zip(group, measured, strict=True):
        row.update(metrics(m, trial, None, at_deflection, density))
        _done(row, planned, planned.covers_path)


def _done(row: dict, planned, trusted: bool) -> None:
    row["trusted"] = trusted
    row["model"] = planned.label
    row["error"] = ""


def _failed(row: dict, exc: Exception) -> None:
    row.update({k: math.nan for k in METRICS})
    row.update(trusted=False, model="", error=str(exc))


def execute(payloads, workers, scheduler):
    """Yield the rows of each payload as they finish: serially, on local processes or on Dask."""
    if not payloads:
        return
    if scheduler:
        yield from _dask(payloads, workers, scheduler)
        return
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers <= 1 or len(payloads) == 1:
        for p in payloads:
            yield run_chunk(p)
        return
    yield from _local(payloads, min(workers, len(payloads)))


def _local(payloads, workers: int):
    """The payloads on `workers` local processes: this one and workers − 1 started ones. This process solves
    chunks while the others start (their imports take a second or more) and between collecting their rows; each
    started process gets one chunk to start with, then up to `QUEUED` at a time, so that it never waits for this
    one."""
    from collections import deque
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    import cloudpickle

    pending, futures, handed = deque(payloads), set(), workers - 1
    with ProcessPoolExecutor(max_workers=workers - 1, mp_context=_context()) as pool:
        try:
            while pending or futures:
                while pending and len(futures) < handed:
                    futures.add(pool.submit(run_chunk, cloudpickle.dumps(pending.popleft())))
                handed = QUEUED * (workers - 1)
                finished = {f for f in futures if f.done()}
                if not finished and not pending:
                    finished = wait(futures, return_when=FIRST_COMPLETED).done
                for f in finished:
                    futures.discard(f)
                    yield f.result()
                if pending:
                    yield run_chunk(pending.popleft())
        finally:
            for f in futures:
                f.cancel()


def _context():
    """Worker processes forked from a server that has imported the models once (started once per session, so
    later sweeps start their workers in milliseconds), or spawned where the platform has no fork server."""
    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(PRELOAD))
    return context


def _dask(payloads, workers, scheduler):
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout="20s")
        except OSError as exc:
            raise InputError("--scheduler", f"cannot reach the Dask scheduler at {scheduler!r} ({exc})") from None
    try:
        futures = client.map(run_chunk, payloads, pure=False)
        for f in as_completed(futures):
            yield f.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


