"""layerjam explore without a browser: the form reads and writes case files as the CLI does, the engine gives
what `layerjam run` writes, the API answers bad input with the key it names and keeps serving."""

import json
import time
import tomllib
import urllib.request
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("plotly")

from layerjam import cli  # noqa: E402
from layerjam.explore import engine, form, presets  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_field_text_is_read_as_the_case_file_reads_a_value():
    assert form.value_of("60 kPa") == "60 kPa"
    assert form.value_of("10") == 10 and form.value_of("0.35") == 0.35
    assert form.value_of("paper") == "paper"
    assert form.value_of("0, 1, 0, -1", "load.path") == [0, 1, 0, -1]
    assert form.value_of('[{ at = "30 mm", force = ["0 N", "-2 N"] }]', "load.point_forces") == [
        {"at": "30 mm", "force": ["0 N", "-2 N"]}]
    fields = {"beam.layers": "12", "load.tip_force[1]": "-2 N", "load.pressure": "", "solver.model": "auto"}
    assert form.mapping_of(fields) == {"beam": {"layers": 12}, "load": {"tip_force": [0, "-2 N"]},
                                       "solver": {"model": "auto"}}


@pytest.mark.parametrize("name", ["finger", "fea_n10", "experiment", "three_point_caruso"])
def test_presets_round_trip_through_the_form_and_the_toml_file(name):
    mapping = presets.presets()[name]
    again = form.mapping_of(form.fields_of(mapping))
    written = tomllib.loads(form.toml_text(again))
    assert written == again
    a, b = engine.case_of(mapping), engine.case_of(written)
    assert a.problem == b.problem and a.options == b.options and a.model.name == b.model.name


def test_auto_is_the_plan_run_makes_when_the_case_names_no_model():
    named = engine.case_of(presets.FINGER)
    unnamed = engine.case_of({k: v for k, v in presets.FINGER.items() if k != "solver"})
    assert named.plan == unnamed.plan


def test_a_problem_starts_the_page_with_its_case_file():
    from layerjam.config import load_case

    case = load_case(EXAMPLES / "fea_n10.toml")
    mapping = presets.mapping_for(case.problem)
    assert mapping["solver"] == {"model": "auto"}
    assert engine.case_of(mapping).problem.beam == case.problem.beam


def test_export_writes_the_files_layerjam_run_writes(tmp_path):
    """curve.csv, profiles.csv and fields.csv byte for byte, summary.json but for the run time."""
    source = EXAMPLES / "fea_n10.toml"
    assert cli.main(["run", str(source), "--out", str(tmp_path / "cli"), "--dpi", "30"]) == 0
    case = engine.case_of(tomllib.loads(source.read_text()))
    engine.export_case(case, engine.solve_case(case), tmp_path / "page", formats=("png",), dpi=30)
    for name in ("curve.csv", "profiles.csv", "fields.csv"):
        assert (tmp_path / "page" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    page, run = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("page", "cli"))
    page.pop("run_time_s"), run.pop("run_time_s")
    assert page == run
    assert sorted(p.name for p in (tmp_path / "page").iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())


class Client:
    """JSON requests to a running explorer (urllib: nothing more to install)."""

    def __init__(self, url: str):
        self.url = url.rstrip("/")

    def call(self, path: str, body=None, raw: bytes | None = None):
        data = raw if raw is not None else None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(self.url + path, data=data, headers={"content-type": "application/json"})
        with urllib.request.urlopen(request, timeout=60) as answer:
            return json.loads(answer.read())

    def answer(self, body: dict) -> dict:
        while body.get("state") == "running":
            time.sleep(0.05)
            body = self.call(f"/api/job/{body['job']}")
        return body


@pytest.fixture(scope="module")
def client():
    from layerjam.explore import notebook

    running = notebook()
    yield Client(running.url)
    running.stop()


def test_the_api_names_the_bad_key_and_keeps_serving(client):
    fields = form.fields_of(presets.FINGER)
    bad = client.call("/api/solve", {"fields": {**fields, "beam.friction": "-1"}})
    assert bad["state"] == "error" and bad["error"]["key"] == "beam.friction"
    assert bad["error"]["message"].startswith("beam.friction ")
    assert client.call("/api/toml", {"fields": {**fields, "load.pressure": "x"}})["error"]["key"] == "load.pressure"
    assert client.call("/api/case", raw=b"[beam\n")["error"]["key"] == "case file"
    bad_csv = client.call("/api/measured", raw=b"time,weight\n1,2\n")
    assert "force" in bad_csv["error"]["message"]
    good = client.answer(client.call("/api/solve", {"fields": fields}))
    assert good["state"] == "done"
    shown = {n["key"]: n["value"] for n in good["payload"]["numbers"]}
    result = engine.solve_case(engine.case_of(presets.FINGER))
    assert shown["first_slip_N"] == result.first_slip
    assert shown["initial_stiffness_N_per_mm"] == result.initial_stiffness


def test_a_slow_solve_reports_progress_and_can_be_cancelled(client):
    fields = form.fields_of({**presets.FINGER, "solver": {"model": "layers", "geometry": "large"}})
    first = client.call("/api/solve", {"fields": fields})
    if first["state"] == "running":
        assert 0 <= first["fraction"] <= 1
        assert client.call(f"/api/job/{first['job']}", {})["job"] == first["job"]  # POST: cancel
        assert client.answer(client.call(f"/api/job/{first['job']}"))["state"] in ("cancelled", "done")
    ok = client.answer(client.call("/api/solve", {"fields": form.fields_of(presets.FINGER)}))
    assert ok["state"] == "done"


def test_layerjam_explore_is_callable_after_the_subpackage_is_imported():
    import layerjam
    import layerjam.explore

    assert callable(layerjam.explore) and callable(layerjam.explore.notebook)


def test_explore_on_a_port_in_use_is_a_one_line_input_error(capsys):
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        assert cli.main(["explore", "--no-browser", "--port", str(port)]) == cli.EXIT_INPUT
    error = capsys.readouterr().err.strip()
    assert error.startswith("layerjam: error: --port cannot listen on") and "\n" not in error


def test_explore_serves_until_ctrl_c_and_stops_cleanly():
    import os
    import signal
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    process = subprocess.Popen([sys.executable, "-m", "layerjam.cli", "explore", "--no-browser"], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = process.stdout.readline()
        assert line.startswith("layerjam explore: serving http://127.0.0.1:")
        url = line.split()[3]
        with urllib.request.urlopen(url, timeout=30) as page:
            assert b'name="case_file"' in page.read()
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 0 and "layerjam explore: stopped" in out and "Traceback" not in err
