"""Benchmark of layerjam explore: the time of one live update (the page's POST /api/solve answered with its
numbers and charts, over HTTP on 127.0.0.1) for each preset, as the preset names its model and with the default
model ("auto"). Every update changes the pressure, so none is answered from the cache. The target is 0.2 s for
the default model. Run with OPENBLAS_NUM_THREADS=1: python benchmarks/bench_explore.py [updates]
"""

from __future__ import annotations

import json
import statistics
import sys
import time
import urllib.request

from layerjam.explore import form, notebook, presets

TARGET_S = 0.2
SLOW_S = 2.0


def post(url: str, body: dict) -> dict:
    request = urllib.request.Request(url, data=json.dumps(body).encode(), headers={"content-type": "application/json"})
    with urllib.request.urlopen(request, timeout=600) as answer:
        return json.loads(answer.read())


def update(url: str, fields: dict) -> tuple[float, float]:
    """(wall, CPU) seconds from the request to the payload, polling the job when it takes longer than the first
    answer; the server runs in this process, so the CPU time is the server's and the client's, and stays
    meaningful on a loaded machine where the wall time is not."""
    started, cpu = time.perf_counter(), time.process_time()
    body = post(url + "api/solve", {"fields": fields})
    while body["state"] == "running":
        time.sleep(0.01)
        with urllib.request.urlopen(url + f"api/job/{body['job']}") as answer:
            body = json.loads(answer.read())
    if body["state"] != "done":
        raise RuntimeError(body)
    return time.perf_counter() - started, time.process_time() - cpu


def main(updates: int = 10) -> None:
    running = notebook()
    try:
        print(f"{'preset':<20} {'model':<12} {'median s':>9} {'max s':>7} {'CPU s':>7}  (target {TARGET_S} s for auto)")
        for name, mapping in presets.presets().items():
            for model in dict.fromkeys([(mapping.get("solver") or {}).get("model", "auto"), "auto"]):
                solver = {**(mapping.get("solver") or {}), "model": model} if model != "auto" else {"model": "auto"}
                fields = form.fields_of({**mapping, "solver": solver})
                first = update(running.url, fields)[0]  # the kernels loaded, the page's first solve
                count = updates if first < SLOW_S else 2  # a slow plan (layers on overhangs): two are enough
                runs = [update(running.url, {**fields, "load.pressure": f"{50 + k} kPa"}) for k in range(count)]
                times, cpu = [r[0] for r in runs], statistics.median(r[1] for r in runs)
                flag = "" if model != "auto" or max(times) <= TARGET_S else "  slower than the target"
                print(f"{name:<20} {model:<12} {statistics.median(times):>9.3f} {max(times):>7.3f} {cpu:>7.3f}{flag}")
    finally:
        running.stop()


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10)
