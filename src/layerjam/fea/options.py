"""Options of the CalculiX model (`[solver]` table with model = "calculix")."""

from __future__ import annotations

from dataclasses import dataclass

from ..options import check_options, option


@dataclass(frozen=True)
class FeaOptions:
    """Options of model "calculix" (package layerjam.fea), CalculiX 2D FE with frictional contact between the
    sheets: mesh, element, contact, penalty and stick slopes (multiples of E/δ), scaling, load control,
    geometry and run controls (lengths in mm, times in s). Needs the `ccx` program.

    Pass it to `layerjam.solve(problem, "calculix", FeaOptions(mesh_size=0.25))`, or the keys as a dict or as
    the case file's [solver] table (quantities with units accepted, "0.25 mm"); `layerjam options calculix`
    lists every field with its default and meaning."""

    mesh_size: float = option(0.5, "element length along the beam, mm", low=0, low_open=True, dimension="length")
    elements_per_layer: int = option(1, "elements through the thickness of each layer", low=1, integer=True)
    element_type: str = option("C3D8I", "brick element of the slab: C3D8I (incompatible modes, no shear "
                               "locking) or C3D8 (full integration, locks in bending; for checks only)",
                               choices=("C3D8I", "C3D8"))
    contact: str = option("node-to-surface", "ccx contact formulation between adjacent layers; "
                          "surface-to-surface is much slower", choices=("node-to-surface", "surface-to-surface"))
    penalty: float = option(10.0, "normal contact penalty as a multiple of E/δ (linear pressure–overclosure "
                            "slope K = penalty·E/δ, N/mm³)", low=0, low_open=True)
    stick_slope: float = option(10.0, "Coulomb stick slope as a multiple of E/δ (tangential stiffness "
                                "λ = stick_slope·E/δ before slip, N/mm³)", low=0, low_open=True)
    poisson: float = option(0.3, "Poisson's ratio ν of the sheets", low=0, high=0.49)
    model_thickness: float = option(0.5, "out-of-plane thickness of the one-element slab, mm; E, p, the "
                                    "penalty and the stick slope are scaled by b / model_thickness",
                                    low=0, low_open=True, dimension="length")
    stiffness_scale: float = option(1e4, "factor on E, penalty and stick slope (p and F kept, displacements "
                                    "divided back) that makes rotations negligible where ccx evaluates contact "
                                    "on the deformed geometry; 1 switches the geometrically linear guard off; "
                                    "not applied with geometry = 'large'",
                                    low=1)
    max_increment: float = option(0.05, "largest load-factor increment of the automatic incrementation",
                                  low=0, low_open=True, high=1)
    time_limit: float = option(1800.0, "wall-clock limit of one ccx run, s", low=0, low_open=True)
    threads: int = option(1, "threads for ccx (OMP_NUM_THREADS); 0 uses every CPU core; more than 1 helps only "
                          "on an idle machine (2 threads ran 5x slower with one core busy)", low=0, integer=True)
    geometry: str = option("small", "kinematics: 'small' (geometrically linear) or 'large' (NLGEOM, the "
                           "cantilever and symmetric three-point bending, whose stack then slides over rigid "
                           "frictionless roller contact; the vacuum then also presses the free ends and "
                           "stiffness_scale is not applied)",
                           choices=("small", "large"))
    control: str = option("force", "how the load is applied: 'force' (the point force ramped) or 'displacement' (the "
                          "load column's mean y displacement prescribed through a stiff load cell, the load is its "
                          "reaction; gets past slip where force control stops; one point load, monotonic path)",
                          choices=("force", "displacement"))
    target_deflection: float = option(0.0, "displacement control: load-point deflection prescribed at the end of the "
                                      "path, mm; 0: the n free sheets' small-deflection value at the full load (at "
                                      "most 0.9 L in large geometry); the curve ends where the reaction reaches the "
                                      "load", low=0, dimension="length")
    free_end: str = option("film", "large geometry: how the vacuum presses the stepped free end of the stack: 'film' "
                           "(the whole stepped envelope, as the bag's film; see fea/film.py) or 'sheets' (each sheet's "
                           "end face only, leaving the strips uncovered by slip unpressed: an artificial stiffening)",
                           choices=("film", "sheets"))
    out_of_plane: str = option("free", "the slab's out-of-plane displacement u_z: 'free' (held on the face "
                               "z = 0 only, the other face free, so σ_zz ≈ 0: plane stress) or 'held' (held on every "
                               "node, E and ν mapped to E(1 + 2ν)/(1 + ν)² and ν/(1 + ν), the plane-stress response "
                               "exactly: a 2D model, no out-of-plane contact slip; passes full slip in NLGEOM)",
                               choices=("free", "held"))
    keep_files: bool = option(False, "keep the ccx working folder (its path goes to result.info['workdir'])",
                              kind=bool)

    def __post_init__(self):
        check_options(self)
