"""The explorer's web app (Starlette): the page, its scripts (Plotly.js from the installed plotly package), and
a JSON API that reads the form as a case-file mapping and solves it through `engine`."""

from __future__ import annotations

import asyncio
import contextlib
import json
import secrets
import shutil
import tempfile
import threading
from collections import OrderedDict
from pathlib import Path

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from ..errors import InputError, LayerjamError, SolverError
from . import engine, form, views
from .jobs import Jobs, PathProgress
from .presets import mapping_for, parse_text, presets

STATIC = Path(__file__).resolve().parent / "static"
#: a solve request waits this long (s) for its answer before the page polls for it
ANSWER_WAIT = 1.0
#: solved cases kept for the sweep, the check and the export of what is on screen
CACHED = 8
PRESSURE_FACTORS = (0.5, 0.625, 0.75, 0.875, 1.0, 1.125, 1.25, 1.375, 1.5)
LAYER_OFFSETS = range(-6, 7)


def plotly_js() -> Path:
    """plotly.min.js as bundled with the plotly package (no CDN)."""
    import plotly

    return Path(plotly.__file__).resolve().parent / "package_data" / "plotly.min.js"


def error_of(exc: BaseException) -> dict:
    """An exception as the page shows it: the key it names (InputError) and its one-line message."""
    if isinstance(exc, InputError):
        return {"key": exc.field, "message": str(exc)}
    if isinstance(exc, SolverError):
        return {"key": "", "message": f"solver error: {exc}"}
    if isinstance(exc, LayerjamError):
        return {"key": "", "message": str(exc)}
    return {"key": "", "message": f"internal error: {type(exc).__name__}: {exc}", "internal": True}


class Explorer:
    """The state of one server: its jobs, the measured curves loaded, the solved cases, the exports."""

    def __init__(self, start=None):
        _preload()
        self.start_fields = form.fields_of(mapping_for(start))
        self.jobs = Jobs(error_of)
        self.measured: dict[str, tuple] = {}
        self.cache: OrderedDict[str, tuple] = OrderedDict()
        self.gates: dict[str, threading.Lock] = {}
        self.lock = threading.Lock()
        self.folder = Path(tempfile.mkdtemp(prefix="layerjam-explore-"))
        start_mapping = form.mapping_of(self.start_fields)
        self.jobs.submit("warm-up", lambda job: self.solved(start_mapping) and {})  # loads the kernels early

    def close(self) -> None:
        self.jobs.cancel_all()
        shutil.rmtree(self.folder, ignore_errors=True)

    # -- solving ---------------------------------------------------------------------------------------
    def solved(self, mapping: dict, progress=None):
        """(case, result, None) of a mapping, from the cache or `engine.solve_case`, one solve per case at a time
        (a second request waits for the first); a partial result of a solver that stopped part-way comes with
        the message instead of None, and is not cached."""
        key = json.dumps(mapping, sort_keys=True)
        with self.lock:
            gate = self.gates.setdefault(key, threading.Lock())
        with gate:
            with self.lock:
                if key in self.cache:
                    self.cache.move_to_end(key)
                    return (*self.cache[key], None)
            case = engine.case_of(mapping)
            try:
                result = engine.solve_case(case, progress)
            except SolverError as exc:
                if exc.partial is None:
                    raise
                return case, exc.partial, f"solver error: {exc}"
            with self.lock:
                self.cache[key] = (case, result)
                while len(self.cache) > CACHED:
                    self.gates.pop(self.cache.popitem(last=False)[0], None)
        return case, result, None

    def main_view(self, job, mapping: dict, token: str | None) -> dict:
        case = engine.case_of(mapping)
        case, result, failure = self.solved(mapping, PathProgress(case.problem, job, (0.0, 0.9)))
        job.report(0.9, "bounds")
        payload = {"numbers": views.numbers(result), "summary": views.clean(_summary(result)),
                   "notes": views.notes(result),
                   "curve": views.curve(result), "states": views.states(result), "shapes": views.shapes(result),
                   "profiles": views.profiles(result), "error": failure}
        payload["bounds"], payload["bounds_note"] = self._bounds(mapping)
        if token in self.measured:
            name, deflection, load = self.measured[token]
            from ..compare import rms_difference

            payload["measured"] = views.clean({"name": name, "deflection": deflection, "load": load,
                                               "rms_mm": rms_difference(result, deflection, load)})
        return payload

    def _bounds(self, mapping: dict):
        """The classic model's jammed and unjammed stiffness for the case, or the reason it has none."""
        try:
            _, result, _ = self.solved(_with_solver(mapping, {"model": "classic"}, output=False))
        except LayerjamError as exc:
            return None, f"no jammed/unjammed bounds: {exc}"
        return views.bounds(result), None

    def sweep_view(self, job, mapping: dict) -> dict:
        """Initial stiffness and first slip against the pressure (0.5 … 1.5 × p) and the layers (n ± 6)."""
        case = engine.case_of(mapping)
        p, n = case.problem.pressure, case.problem.beam.layers
        axes = {"pressure": ("load", "pressure", [p * f for f in PRESSURE_FACTORS], lambda v: f"{v!r} MPa"),
                "layers": ("beam", "layers", [n + k for k in LAYER_OFFSETS if n + k >= 2], int)}
        total = sum(len(a[2]) for a in axes.values())
        done, out = 0, {"current": {"pressure_MPa": p, "layers": n}}
        base = _with_solver(mapping, mapping.get("solver", {}), output=False)
        for axis, (table, key, values, written) in axes.items():
            points = []
            for v in values:
                job.report(done / total, f"{axis} = {v:.4g}")
                trial = json.loads(json.dumps(base))
                trial[table][key] = written(v)
                try:
                    point = views.sweep_point(self.solved(trial)[1])
                except LayerjamError as exc:
                    point = {"error": str(exc)}
                points.append({"value": v, **point})
                done += 1
            out[axis] = points
        return views.clean(out)

    def check_view(self, job, mapping: dict) -> dict:
        """The page's case against the layer-wise model as `layerjam compare --models ...,layers` plans it
        (`layerjam.app.compare_case`: the case's [solver] keys that `layers` has)."""
        from ..app import compare_case

        case = engine.case_of(mapping)
        case, result, _ = self.solved(mapping, PathProgress(case.problem, job, (0.0, 0.2)))
        if case.plan.model == "layers":
            raise InputError("solver.model", "is already the layer-wise model; choose another to check against it")
        (reference,), _ = compare_case(case, ["layers"], strict=True,
                                       progress=lambda plan: PathProgress(plan.problem, job, (0.2, 0.95)))
        job.report(0.95, "deflection table")
        return views.check(result, reference)

    def export_view(self, job, mapping: dict, token: str | None, formats: tuple[str, ...]) -> dict:
        """What `layerjam run` writes for the case, in a folder of its own, and a zip of it."""
        case = engine.case_of(mapping)
        case, result, failure = self.solved(mapping, PathProgress(case.problem, job, (0.0, 0.5)))
        if failure:
            raise InputError("", f"{failure}; nothing exported")
        from ..plot import FORMATS

        if not formats or any(f not in FORMATS for f in formats):
            raise InputError("formats", f"must be among {', '.join(FORMATS)}, got {', '.join(formats)}")
        job.report(0.5, "writing files and figures")
        name, measured = ("", None)
        if token in self.measured:
            name, *curve = self.measured[token]
            measured = tuple(curve)
        folder = self.folder / secrets.token_hex(8)
        engine.export_case(case, result, folder / "results", formats=formats, measured=measured, name=name)
        shutil.make_archive(str(folder / "results"), "zip", folder / "results")
        files = sorted(p.name for p in (folder / "results").iterdir() if not p.name.startswith("."))
        return {"token": folder.name, "files": ["results.zip", *files]}

    def file(self, token: str, name: str) -> Path | None:
        folder = self.folder / token
        path = folder / name if name == "results.zip" else folder / "results" / name
        inside = path.resolve().parent in (folder.resolve(), (folder / "results").resolve())
        return path if inside and path.is_file() and token.isalnum() else None

    def load_measured(self, text: str, name: str) -> dict:
        path = self.folder / f"measured-{secrets.token_hex(4)}.csv"
        path.write_text(text, encoding="utf-8")
        deflection, load = engine.measured_curve(path)
        token = secrets.token_hex(8)
        self.measured[token] = (name, deflection, load)
        return {"token": token, "name": name, "points": len(load)}


def _preload() -> None:
    """Import the models and matplotlib's ticker (which the shapes' round loads use) before any job thread: two
    threads importing one module at once can see it half initialised."""
    import matplotlib.ticker  # noqa: F401

    from .. import models, plot  # noqa: F401

    for name in models.names():
        try:
            models.get(name)
        except InputError:  # a model this installation lacks: its cases say so when solved
            pass


def _summary(result) -> dict:
    from ..export import summary

    return summary(result)


def _with_solver(mapping: dict, solver: dict, output: bool = True) -> dict:
    """A copy of `mapping` with the [solver] table `solver` (and without [output] unless `output`)."""
    out = {k: v for k, v in json.loads(json.dumps(mapping)).items() if k != "solver" and (output or k != "output")}
    if solver:
        out["solver"] = dict(solver)
    if not output:
        out["output"] = {"figures": False}
    return out


def make_app(start=None) -> Starlette:
    """The Starlette app of the explorer, starting from `start` (see `presets.mapping_for`)."""
    script = plotly_js()  # ImportError here, before anything listens, if the extra 'explore' is missing
    state = Explorer(start)

    async def index(request: Request):
        return HTMLResponse((STATIC / "index.html").read_text(encoding="utf-8"))

    async def plotly(request: Request):
        return FileResponse(script, media_type="text/javascript")

    async def favicon(request: Request):
        return Response(status_code=204)

    async def start_info(request: Request):
        return JSONResponse({"schema": form.SCHEMA, "fields": state.start_fields, "presets": list(presets())})

    async def preset(request: Request):
        found = presets().get(request.path_params["name"])
        if found is None:
            return JSONResponse({"error": {"key": "preset", "message": "preset is not known"}}, status_code=404)
        return JSONResponse({"fields": form.fields_of(found)})

    async def case_file(request: Request):
        try:
            mapping = parse_text((await request.body()).decode("utf-8-sig"))
        except (InputError, UnicodeDecodeError) as exc:
            return JSONResponse({"error": error_of(exc if isinstance(exc, InputError) else
                                                   InputError("case file", "is not UTF-8 text"))})
        return JSONResponse({"fields": form.fields_of(mapping)})

    async def parsed(request: Request):
        """(body, mapping, None) of a request whose body has the form's fields, or (body, None, error)."""
        body = await request.json()
        try:
            mapping = form.mapping_of(body.get("fields") or {})
            engine.case_of(mapping)
        except InputError as exc:
            return body, None, error_of(exc)
        return body, mapping, None

    def submitted(channel: str, work):
        async def handler(request: Request):
            body, mapping, error = await parsed(request)
            if error:
                return JSONResponse({"state": "error", "error": error})
            job = state.jobs.submit(channel, lambda j: work(j, mapping, body))
            await asyncio.to_thread(job.finished.wait, ANSWER_WAIT)
            return JSONResponse(job.status())
        return handler

    async def job_status(request: Request):
        job = state.jobs.get(request.path_params["job"])
        if job is None:
            return JSONResponse({"state": "error", "error": {"key": "", "message": "no such job"}}, status_code=404)
        if request.method == "POST":
            job.cancel()
        return JSONResponse(job.status())

    async def toml(request: Request):
        _, mapping, error = await parsed(request)
        if error:
            return JSONResponse({"error": error})
        return Response(form.toml_text(mapping), media_type="application/toml",
                        headers={"Content-Disposition": 'attachment; filename="case.toml"'})

    async def measured(request: Request):
        name = request.headers.get("x-filename", "measured.csv")
        try:
            text = (await request.body()).decode("utf-8-sig")
            return JSONResponse(await asyncio.to_thread(state.load_measured, text, name))
        except InputError as exc:
            return JSONResponse({"error": error_of(exc)})
        except UnicodeDecodeError:
            return JSONResponse({"error": {"key": "measured", "message": "measured CSV is not UTF-8 text"}})

    async def download(request: Request):
        path = state.file(request.path_params["token"], request.path_params["name"])
        if path is None:
            return Response("not found", status_code=404)
        return FileResponse(path, filename=path.name)

    routes = [
        Route("/", index),
        Route("/favicon.ico", favicon),
        Route("/static/plotly.min.js", plotly),
        Mount("/static", StaticFiles(directory=STATIC)),
        Route("/api/start", start_info),
        Route("/api/preset/{name}", preset),
        Route("/api/case", case_file, methods=["POST"]),
        Route("/api/solve", submitted("main", lambda j, m, b: state.main_view(j, m, b.get("measured"))),
              methods=["POST"]),
        Route("/api/sweep", submitted("sweep", lambda j, m, b: state.sweep_view(j, m)), methods=["POST"]),
        Route("/api/check", submitted("check", lambda j, m, b: state.check_view(j, m)), methods=["POST"]),
        Route("/api/export", submitted("export", lambda j, m, b: state.export_view(
            j, m, b.get("measured"), tuple(b.get("formats") or ("png", "svg")))), methods=["POST"]),
        Route("/api/job/{job}", job_status, methods=["GET", "POST"]),
        Route("/api/toml", toml, methods=["POST"]),
        Route("/api/measured", measured, methods=["POST"]),
        Route("/api/files/{token}/{name}", download),
    ]
    @contextlib.asynccontextmanager
    async def lifespan(app):
        yield
        state.close()

    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.explorer = state
    return app
