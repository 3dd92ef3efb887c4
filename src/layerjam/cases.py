"""The paper's two cases (Section 5) as ready-made Problems, in N, mm, MPa."""

from __future__ import annotations

from .problem import Beam, Loads, Problem, ThreePointBending


def paper_fea(layers: int = 10, tip_force: float = 5.5, **problem_fields) -> Problem:
    """The FEA case: L = 40, b = 20, h = 5 mm, E = 300 MPa, μ = 0.5, p = 0.1 MPa, downward tip force (N)."""
    beam = Beam(length=40.0, width=20.0, height=5.0, layers=layers, youngs_modulus=300.0, friction=0.5)
    return Problem(beam=beam, pressure=0.1, loads=Loads(tip_force=(0.0, -tip_force)), **problem_fields)


def paper_experiment(tip_force: float = 4.0, **problem_fields) -> Problem:
    """The experiment: 20 PVC sheets, L = 100, b = 20, h = 5 mm, E = 755 MPa, μ = 0.55, p = 60 kPa."""
    beam = Beam(length=100.0, width=20.0, height=5.0, layers=20, youngs_modulus=755.0, friction=0.55)
    return Problem(beam=beam, pressure=0.06, loads=Loads(tip_force=(0.0, -tip_force)), **problem_fields)


def caruso_strip(force: float = 9.0, **problem_fields) -> Problem:
    """Caruso et al. 2023's three-point bending test: 20 paper sheets of 0.1 mm, 180 × 60 mm on rollers 100 mm
    apart (40 mm overhangs), E = 1.7 GPa, μ = 0.55, p = 68 kPa, downward machine force (N) at mid-span."""
    beam = Beam(length=180.0, width=60.0, height=2.0, layers=20, youngs_modulus=1700.0, friction=0.55)
    return Problem(beam=beam, pressure=0.068, loads=Loads(force=-force), support=ThreePointBending(span=100.0),
                   **problem_fields)
