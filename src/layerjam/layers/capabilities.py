"""What the layer-wise model solves and where the validation report trusts it (layerjam.capabilities)."""

from ..capabilities import REGIMES, Capabilities, Claim

#: the supports on whose rollers the stack slides in large geometry (layers/rollers.py)
ROLLERS = frozenset({"three_point", "four_point", "simply_supported"})
CAPABILITIES = Capabilities(
    large_geometry=frozenset({"cantilever", *ROLLERS}),
    large_loads=frozenset({"tip_force", "tip_moment", "distributed", "force", "point_forces"}), large_rollers=ROLLERS,
    curved=frozenset({"cantilever"}), curved_small=False,  # in large geometry only (layers/curved.py)
    large_unpressed=False,  # free sheets in large geometry: its Newton does not converge (tests/test_caveats.py)
    contact_laws=frozenset({"vacuum", "curvature"}), surface=True, speed=1, auto=True, reference=True,
    trust=(
        Claim(frozenset(REGIMES), "docs/VALIDATION.md: the reference in small deflections, within 0.3 % of "
              "independent references (OpenSees) on cantilevers, three- and four-point bending, overhangs and "
              "clamped beams", geometries=frozenset({"small"})),
        Claim(frozenset({"full jamming"}), "tests/test_layers_large.py: the elastica in the stuck and frictionless "
              "limits", supports=frozenset({"cantilever"}), geometries=frozenset({"large"}),
              requires=frozenset({"straight"})),
        Claim(frozenset(REGIMES), "docs/VALIDATION.md, 'Large deflections': the reference there, with the curvature "
              "law (an outside contact FE check agrees within 1 % past slip, issue 21)",
              supports=frozenset({"cantilever"}), geometries=frozenset({"large"}),
              variant=(("contact_pressure", "curvature"),), requires=frozenset({"straight"})),
        Claim(frozenset({"full jamming"}), "tests/test_layers_curved.py::test_stuck_curved_stack_is_the_elastica_of_"
              "the_solid_section: the elastica of a curved strip (itself Castigliano's at small loads), ≤ 0.1 %",
              supports=frozenset({"cantilever"}), geometries=frozenset({"large"}), excludes=frozenset({"straight"})),
        Claim(frozenset(REGIMES), "tests/test_layers_curved.py: the frictionless limit (the curved elastica of n "
              "free sheets) and the continuum model's curved cantilever through slip with the vacuum law (≤ 0.2 %); "
              "the curvature law on the current curvature κ0 + ψ', as validated on straight cantilevers "
              "(docs/curved-stacks.md)", supports=frozenset({"cantilever"}), geometries=frozenset({"large"}),
              variant=(("contact_pressure", "curvature"),), excludes=frozenset({"straight"})),
        Claim(frozenset({"full jamming"}), "tests/test_layers_rollers.py::test_jammed_and_frictionless_stacks_are_"
              "the_elastica_of_a_strip_sliding_over_rollers: the elastica of a strip sliding over frictionless "
              "rollers in the stuck and frictionless limits (≤ 0.5 %)", supports=ROLLERS,
              geometries=frozenset({"large"})),
        Claim(frozenset(REGIMES), "tests/test_layers_rollers.py::test_small_rotations_equal_the_small_geometry_model_"
              "through_slip (three-, four-point bending, an off-centre force, ≤ 0.5 % of the small-deflection "
              "reference) and ::test_caruso_strips_match_small_geometry_at_small_loads_and_soften_past_slip; the "
              "curvature law as on the cantilever", supports=ROLLERS, geometries=frozenset({"large"}),
              variant=(("contact_pressure", "curvature"),)),
    ))
