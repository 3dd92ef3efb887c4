"""The shear force the continuum section laws see in large geometry (`shear_measure`, docs/cljm.md): the mean of Q
out to the load, which the laws' straight-beam derivation cannot tell from the local Q."""

import numpy as np
import pytest

import layerjam as lj
from layerjam.cljm import CljmOptions
from layerjam.errors import UnsupportedFeatureError
from layerjam.layers import LayersOptions

LOADS = (4.5, 5.5)


@pytest.fixture(scope="module")
def fea():
    return lj.paper_fea(10, LOADS[-1], profile_load_factors=tuple(f / LOADS[-1] for f in LOADS))


@pytest.fixture(scope="module")
def stack(fea):
    return lj.solve(fea, "layers", LayersOptions(geometry="large", elements=320))


def test_the_outboard_mean_meets_the_layer_wise_model_in_large_geometry_past_slip(fea, stack):
    default = lj.solve(fea, "cljm", CljmOptions())  # the vacuum law, as the stack's
    local = lj.solve(fea, "cljm", CljmOptions(shear_measure="local"))
    assert default.info["options"]["shear_measure"] == "outboard"
    for force in LOADS:  # tip rotation 0.2 and 0.45 rad
        reference = stack.deflection_at(force=force)
        assert default.deflection_at(force=force) == pytest.approx(reference, rel=5e-3)
        assert local.deflection_at(force=force) > 1.08 * reference  # the local Q: +10 % and +27 %


def test_the_measure_is_the_local_shear_on_the_straight_beam_and_on_the_solid_stack(fea):
    small = [lj.solve(fea, "cljm", CljmOptions(geometry="small", shear_measure=m)) for m in ("local", "outboard")]
    assert small[1].deflection[-1] == pytest.approx(small[0].deflection[-1], rel=1e-9)
    stuck = lj.paper_fea(10, 3.0)  # below first slip the section law does not depend on Q
    large = [lj.solve(stuck, "cljm", CljmOptions(shear_measure=m)) for m in ("local", "outboard")]
    assert large[1].deflection[-1] == pytest.approx(large[0].deflection[-1], rel=1e-9)


def test_the_fields_keep_the_physical_shear_force(fea):
    result = lj.solve(fea, "cljm")
    theta = result.fields["theta"][-1]
    tip = fea.loads.tip_force
    normal = np.stack([-np.sin(theta), np.cos(theta)])
    np.testing.assert_allclose(result.fields["Q"][-1], -(np.array(tip) @ normal), rtol=1e-5)  # to the shape tolerance


def test_the_outboard_mean_is_a_cantilever_option():
    bending = lj.Problem(beam=lj.paper_fea(10).beam, pressure=0.1, loads=lj.Loads(force=-5.0),
                         support=lj.ThreePointBending(span=30.0))
    with pytest.raises(UnsupportedFeatureError, match="shear_measure"):
        lj.solve(bending, "cljm", CljmOptions(shear_measure="outboard"))
    assert lj.solve(bending, "cljm").info["options"]["shear_measure"] == "local"
