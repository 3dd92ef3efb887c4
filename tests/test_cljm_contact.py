"""The curvature contact law in the finite-n continuum variant (docs/cljm.md, issue 10): exact reductions to the
vacuum law and agreement with the layer-wise model under the same law."""

import dataclasses

import numpy as np
import pytest

import layerjam as lj
from layerjam import cases
from layerjam.cljm.options import CljmOptions
from layerjam.errors import InputError, UnsupportedFeatureError
from layerjam.layers.options import LayersOptions

SMALL = dict(geometry="small")
#: the finite-n variant against `layers` (400 elements, 100 steps) under the vacuum law on the cases below: the
#: largest difference measured is 0.26 % (experiment, 2.8 N); the curvature law must agree as well
AGREEMENT = 0.003


def curve(problem, contact, **options):
    return lj.solve(problem, "cljm", CljmOptions(contact_pressure=contact, **SMALL, **options))


def test_frictionless_is_the_vacuum_law():
    problem = dataclasses.replace(cases.paper_fea(10, 0.5),
                                  beam=dataclasses.replace(cases.paper_fea(10).beam, friction=0.0))
    a, b = curve(problem, "vacuum"), curve(problem, "curvature")
    assert np.array_equal(a.deflection, b.deflection)


def test_pure_axial_load_is_the_vacuum_law():
    problem = cases.paper_fea(10, 0.0)
    problem = dataclasses.replace(problem, loads=dataclasses.replace(problem.loads, tip_force=(50.0, 0.0)))
    options = dict(contact_pressure="curvature", geometry="large")
    b = lj.solve(problem, "cljm", CljmOptions(**options))
    assert np.all(b.fields["N"][-1] == 50.0)  # the sheets carry N (the law sees S_k and f_k·N) ...
    assert np.all(b.extras["pressure"] == problem.pressure)  # ... and κ = 0: p_k = p exactly
    a = lj.solve(problem, "cljm", CljmOptions(geometry="large"))
    assert np.array_equal(a.fields["theta"], b.fields["theta"])


def test_full_jamming_is_the_vacuum_law():
    problem = cases.paper_fea(10, 3.2)  # first slip at 3.33 N
    a, b = curve(problem, "vacuum"), curve(problem, "curvature")
    assert np.array_equal(a.deflection, b.deflection)
    assert b.extras["pressure"].max() > 1.02 * problem.pressure  # the pressure rose, the jammed stack ignores it
    assert b.first_slip == pytest.approx(a.first_slip)  # the tip (M = 0, p_k = p) slips first


@pytest.mark.parametrize("case, loads", [("fea", (4.0, 5.5)), ("experiment", (2.8, 3.0))])
def test_agrees_with_layers(case, loads):
    problem = cases.paper_fea(10, loads[-1]) if case == "fea" else cases.paper_experiment(loads[-1])
    for contact in ("vacuum", "curvature"):
        cl = curve(problem, contact)
        ly = lj.solve(problem, "layers", LayersOptions(contact_pressure=contact, elements=400, steps=100))
        for force in loads:
            a, b = (float(np.interp(force, r.load, r.deflection)) for r in (cl, ly))
            assert a == pytest.approx(b, rel=AGREEMENT), (contact, force)
    vacuum = float(np.interp(loads[-1], curve(problem, "vacuum").load, curve(problem, "vacuum").deflection))
    assert float(np.interp(loads[-1], cl.load, cl.deflection)) < 0.8 * vacuum  # the law matters here


def test_options():
    with pytest.raises(InputError, match="solver.contact_pressure"):
        CljmOptions(formulation="paper", contact_pressure="curvature")
    with pytest.raises(UnsupportedFeatureError):
        lj.solve(cases.paper_fea(10, 4.0), "cljm", CljmOptions(formulation="continuum",
                                                                contact_pressure="curvature"))
