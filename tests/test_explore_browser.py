"""layerjam explore in a real browser (Playwright driving Debian's chromium): the page loads, follows the form,
names bad input beside its field, and shows the numbers `layerjam run` gives for the case it downloads and
exports; it makes no request off the machine.

Set LAYERJAM_EXPLORE_SCREENSHOT=docs/images/explore.png to write the documentation's screenshot as well.
"""

import csv
import json
import os
import shutil
import tomllib
from pathlib import Path
from urllib.parse import urlparse

import pytest

pytest.importorskip("starlette")
playwright = pytest.importorskip("playwright.sync_api")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (apt-get install chromium)")

from layerjam import cli  # noqa: E402
from layerjam.explore import notebook  # noqa: E402

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
#: the finger preset with 20 layers under 60 kPa, written by hand (what the test types into the page)
FINGER_20 = """
[beam]
length = "80 mm"
width = "15 mm"
height = "3 mm"
layers = 20
youngs_modulus = "4 GPa"
friction = 0.35
[load]
pressure = "60 kPa"
tip_force = ["0 N", "-1.5 N"]
[output]
stations = ["10 mm", "40 mm"]
load_factors = [0.5, 1.0]
"""
REQUESTS: list[str] = []


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    running = notebook()
    with playwright.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM, headless=True, args=ARGS,
            viewport={"width": 1500, "height": 1300}, accept_downloads=True)
        context.on("request", lambda request: REQUESTS.append(request.url))
        tab = context.new_page()
        tab.set_default_timeout(60000)
        tab.goto(running.url)
        tab.wait_for_selector("body[data-solved]")
        yield tab
        context.close()
    running.stop()


def idle(page) -> None:
    page.wait_for_selector('body[data-busy="0"]')


def shown(page, key: str) -> float:
    """The full-precision number behind a result's text (its title), checked against the text itself."""
    element = page.locator(f'#numbers [data-key="{key}"]')
    value = float(element.get_attribute("title"))
    assert float(element.inner_text().split()[0]) == pytest.approx(value, rel=1e-4)
    return value


def run_cli(case: Path, out: Path, *extra: str) -> dict:
    assert cli.main(["run", str(case), "--out", str(out), *extra]) == 0
    return json.loads((out / "summary.json").read_text())


def test_the_page_loads_with_every_input_named_by_its_case_key(page):
    assert page.title() == "layerjam explore"
    names = page.eval_on_selector_all("#form [name]", "els => els.map(e => e.name)")
    assert {"beam.layers", "load.pressure", "support.span", "solver.model", "load.tip_force[1]"} <= set(names)
    assert page.locator('select[name="solver.model"] option').first.get_attribute("value") == "auto"
    assert shown(page, "first_slip_N") > 0
    assert page.locator("#plot-curve .main-svg").count() > 0


def test_layers_and_pressure_update_first_slip_to_what_run_gives(page, tmp_path):
    before = shown(page, "first_slip_N")
    page.fill('[name="beam.layers"]', "20")
    page.fill('[name="load.pressure"]', "60 kPa")
    idle(page)
    (tmp_path / "case.toml").write_text(FINGER_20)
    summary = run_cli(tmp_path / "case.toml", tmp_path / "out", "--no-figures")
    assert shown(page, "first_slip_N") == pytest.approx(summary["first_slip_N"], rel=1e-12) != before
    # without figures run solves other steps (no round loads for the shapes): the large-geometry secant moves a bit
    assert shown(page, "initial_stiffness_N_per_mm") == pytest.approx(summary["initial_stiffness_N_per_mm"], rel=1e-5)


def test_a_bad_value_shows_an_alert_beside_its_field_and_the_server_keeps_serving(page):
    good = shown(page, "first_slip_N")
    page.fill('[name="beam.layers"]', "abc")
    idle(page)
    alert = page.locator('[role="alert"][data-alert-for="beam.layers"]')
    assert alert.inner_text().startswith("beam.layers ") and "abc" in alert.inner_text()
    assert page.request.get(page.url + "api/start").ok
    page.fill('[name="beam.layers"]', "20")
    idle(page)
    assert alert.inner_text() == "" and shown(page, "first_slip_N") == good


@pytest.fixture(scope="module")
def measured(tmp_path_factory) -> Path:
    """A measured curve: every third step of the case with μ = 0.4 as `layerjam run` writes it."""
    folder = tmp_path_factory.mktemp("measured")
    (folder / "other.toml").write_text(FINGER_20.replace("friction = 0.35", "friction = 0.4"))
    run_cli(folder / "other.toml", folder / "other", "--no-figures")
    with (folder / "other" / "curve.csv").open() as handle:
        rows = list(csv.DictReader(handle))[::3]
    path = folder / "measured.csv"
    path.write_text("deflection_mm,load_N\n" + "".join(f"{r['deflection_mm']},{r['load_N']}\n" for r in rows))
    return path


def test_a_measured_csv_is_overlaid_with_its_rms_difference(page, measured):
    page.set_input_files('input[name="measured"]', str(measured))
    page.wait_for_selector('#numbers [data-key="rms_difference_mm"]')
    idle(page)
    assert shown(page, "rms_difference_mm") > 0
    assert "measured (measured.csv)" in page.inner_text("#plot-curve")


def test_the_downloaded_case_run_by_the_cli_gives_the_numbers_and_files_on_the_page(page, measured, tmp_path, capsys):
    with page.expect_download() as download:
        page.click("#download-case")
    case = tmp_path / "case.toml"
    download.value.save_as(case)
    assert tomllib.loads(case.read_text())["beam"]["layers"] == 20
    capsys.readouterr()
    summary = run_cli(case, tmp_path / "cli", "--dpi", "30", "--data", str(measured))
    printed = next(line for line in capsys.readouterr().out.splitlines() if "RMS difference" in line)
    assert f"{shown(page, 'rms_difference_mm'):.4g} mm" in printed
    for key in ("first_slip_N", "initial_stiffness_N_per_mm"):
        assert shown(page, key) == pytest.approx(summary[key], rel=1e-12), key
    at_load = summary.get("deflection_mm", summary["final"]["deflection_mm"])  # the path is 0 → 1
    assert shown(page, "deflection_mm") == pytest.approx(at_load, rel=1e-12)
    page.click("#run-export")
    link = page.locator('#export-files a[download="summary.json"]')
    link.wait_for()
    exported = json.loads(page.request.get(page.url.rstrip("/") + link.get_attribute("href")).body())
    exported.pop("run_time_s"), summary.pop("run_time_s")
    assert exported == summary
    curve = page.locator('#export-files a[download="curve.csv"]').get_attribute("href")
    assert page.request.get(page.url.rstrip("/") + curve).body() == (tmp_path / "cli" / "curve.csv").read_bytes()


def test_the_check_with_the_layer_wise_model_shows_the_difference(page):
    page.click("#run-check")
    page.wait_for_selector("#check-out table")
    assert page.locator('#check-out [data-check-key="first_slip_N"]').count() == 1
    assert "layer-wise" in page.inner_text("#check-out")


def test_a_screenshot_of_the_page(page, tmp_path):
    page.wait_for_selector("#plot-sweep-layers .main-svg")
    page.wait_for_timeout(500)
    path = tmp_path / "explore.png"
    page.screenshot(path=str(path), full_page=True)
    assert path.stat().st_size > 20000
    if os.environ.get("LAYERJAM_EXPLORE_SCREENSHOT"):
        shutil.copyfile(path, os.environ["LAYERJAM_EXPLORE_SCREENSHOT"])


def test_a_case_file_loads_into_the_form(page):
    page.set_input_files('input[name="case_file"]', str(Path(__file__).resolve().parents[1] / "examples" /
                                                         "experiment.toml"))
    page.wait_for_function("document.querySelector('[name=\"beam.length\"]').value === '100 mm'")  # was 80 mm
    idle(page)
    assert page.input_value('[name="solver.formulation"]') == "paper"  # a key without a field of its own
    assert page.input_value('[name="solver.model"]') == "cljm"
    assert "paper CLJM" in page.inner_text("#model-chosen")


def test_the_page_made_no_request_off_the_machine():
    assert REQUESTS
    off = [u for u in REQUESTS if urlparse(u).scheme not in ("data", "blob")
           and urlparse(u).hostname not in ("127.0.0.1", "localhost")]
    assert not off
