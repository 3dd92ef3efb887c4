"""CalculiX in small geometry under displacement control past the section law's Q_slip (docs/fea.md, "Where the
runs stop"): with the default stick slope ccx stalls there on the tip-loaded cantilever, with 1·E/δ it runs on and
follows the layer-wise model."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import layerjam as lj
from layerjam import models, validate, validate_cases
from layerjam.errors import SolverError
from layerjam.fea import FeaOptions

needs_ccx = pytest.mark.skipif(shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
                               reason="CalculiX ccx not installed (apt-get install calculix-ccx)")


def test_report_runs_calculix_under_displacement_control_where_force_control_stops():
    options = {tag: next(v for v in validate_cases.variants(False, tag, n) if v.model == "calculix").options
               for tag, n in (("fea_n10", 10), ("fea_n25", 25), ("experiment", 20), (validate_cases.CARUSO, 20))}
    assert options["fea_n10"].get("control", "force") == "force"  # complete, and the same curve
    assert options[validate_cases.CARUSO].get("control", "force") == "force"  # stops at 7.2 N under both controls
    for tag in ("fea_n25", "experiment"):
        assert options[tag]["control"] == "displacement" and options[tag]["stick_slope"] == 1.0
    assert "prescribed up to 60 mm" in validate._control_note(options["experiment"])
    assert "prescribed up to" not in validate._control_note(options["fea_n25"])  # runs to the full load


@pytest.mark.ccx
@pytest.mark.slow
@needs_ccx
def test_experiment_cantilever_runs_past_q_slip_with_a_soft_stick():
    """The experiment case (n = 20, 4 mm mesh), prescribed to 8 mm: with stick slope 10·E/δ ccx stops at
    2.2003 N = Q_slip (measured on a 1 mm mesh, 118 s); with 1·E/δ it reaches the prescribed deflection (about
    2.5 N) and is within 0.5 % of the layer-wise model at 2.0–2.4 N (measured −0.10 % at 2 N, +0.11 % at 2.2 N,
    −0.24 % at 2.4 N; on a 2 mm mesh, 3 times as long, +0.06 %, +0.29 %, −0.08 %; on a 1 mm mesh +0.13 %, +0.16 %,
    0.00 %)."""
    forces = (2.0, 2.2, 2.4)
    problem = lj.paper_experiment(4.0)
    with pytest.raises(SolverError, match="prescribed deflection was reached first") as stop:
        lj.solve(problem, "calculix", FeaOptions(mesh_size=4.0, control="displacement", stick_slope=1.0,
                                                 max_increment=0.5, target_deflection=8.0))
    fe = stop.value.partial
    assert fe.load[-1] > 2.4 and fe.deflection[-1] == pytest.approx(8.0, rel=0.02)
    model = models.get("layers")
    landing = lj.paper_experiment(4.0, profile_load_factors=tuple(f / 4.0 for f in forces))  # one layer-wise solve
    layers = model.solve(landing, model.options_type(geometry="small", elements=640))
    for force in forces:
        assert np.interp(force, fe.load, fe.deflection) == pytest.approx(
            layers.deflection_at(force=force, resolve=False), rel=5e-3)
