"""The bag's film over the stepped free end of a stack in large geometry (NLGEOM).

When frictionless or slipping sheets bend, their free ends stagger: at interface k the face of one sheet runs
past the other's end by the slip g_k. Pressing each sheet's end face alone leaves that strip of face (length
g_k) unpressed, so the stack loses a force p·b·g_k normal to the sheets at the tip: an artificial restoring force
p·b·Σg_k ≈ p·b·(h − δ)·θ_tip (frictionless), the stiffening that made a frictionless pressed stack 14 times too
stiff at the paper's 0.1 MPa. The film presses the whole stepped envelope instead: its pressure on the chord from
the bottom corner B_k of sheet k to B_(k+1) covers the end face of sheet k and the step above it, and the chords
T_k → T_(k+1) between top corners cover the step and the next end face. Half the pressure on each set of chords
and on the two outermost end faces presses every end face and every step exactly once; with no steps each
sheet's corners carry half of p·b·δ each, as the end pressure did.

The chords are faces of auxiliary bricks (one per chord, extending a length δ into the stack, floating inner
nodes) of a modulus `FILM_MODULUS` × p, which carry no load of their own (the pressure acts on the corner nodes);
their coupling of adjacent sheets, ~FILM_MODULUS·p·t per mm of step, is 10⁻³ of the step pressure's.
"""

from __future__ import annotations

from dataclasses import dataclass

#: the auxiliary bricks' Young's modulus as a multiple of the (model) pressure
FILM_MODULUS = 1e-3
#: brick face at x = x_(i+1) (ccx numbering, see deck)
FACE_RIGHT = 4


@dataclass(frozen=True)
class Film:
    """Deck lines of the film: `model` (nodes, elements, material, section; before the steps), `boundary` (u_z of
    the floating nodes on z = 0), `loads` (the *DLOAD lines of the pressure step)."""

    model: list[str]
    boundary: list[str]
    loads: list[str]


def film(corners: list[tuple[list[int], list[int]]], x_tip: float, ys: list[tuple[float, float]], delta: float,
         thickness: float, pressure: float, first_node: int, first_element: int, end_faces: list[str],
         held_z: bool = False) -> Film:
    """The film over the free end at x = `x_tip` (mm) of a stack whose sheet k has bottom-corner nodes
    `corners[k][0]` = (z = 0, z = t) and top-corner nodes `corners[k][1]` at heights `ys[k]` = (bottom, top)
    (mm); `pressure` in model MPa; `end_faces` = the *DLOAD element-face labels ("element,P4") of the bottom and
    top sheets' end faces, each pressed with half the pressure (a face listed twice gets it in full). Node and
    element ids start at `first_node` and `first_element`. The floating nodes are held in z on the face z = 0, and on
    both faces with `held_z` (the deck's `out_of_plane = "held"`)."""
    n = len(corners)
    chords = [(corners[k][0], corners[k + 1][0], ys[k][0], ys[k + 1][0]) for k in range(n - 1)]
    chords += [(corners[k][1], corners[k + 1][1], ys[k][1], ys[k + 1][1]) for k in range(n - 1)]
    nodes, elements, floating, loads = ["*NODE"], ["*ELEMENT,TYPE=C3D8,ELSET=FILM"], [], []
    nid, eid = first_node, first_element
    for lower, upper, y0, y1 in chords:
        inner = {}  # floating nodes a length δ inside the stack, (corner, z) -> id
        for z, (a, b) in enumerate(zip(lower, upper, strict=True)):
            for key, y in ((a, y0), (b, y1)):
                inner[key] = nid
                nodes.append(f"{nid},{x_tip - delta:.12g},{y:.12g},{z * thickness:.12g}")
                nid += 1
        floating += [inner[lower[0]], inner[upper[0]]] + ([inner[lower[1]], inner[upper[1]]] if held_z else [])
        # counter-clockwise in x–y: inner-lower, chord-lower, chord-upper, inner-upper; face 4 is the chord
        ids = [inner[lower[0]], lower[0], upper[0], inner[upper[0]],
               inner[lower[1]], lower[1], upper[1], inner[upper[1]]]
        elements.append(f"{eid}," + ",".join(map(str, ids)))
        loads.append(f"{eid},P{FACE_RIGHT},{pressure / 2:.12g}")
        eid += 1
    loads += [f"{face},{pressure * end_faces.count(face) / 2:.12g}" for face in dict.fromkeys(end_faces)]
    model = nodes + elements + ["*MATERIAL,NAME=FILM", "*ELASTIC", f"{FILM_MODULUS * pressure:.12g},0.0",
                                "*SOLID SECTION,ELSET=FILM,MATERIAL=FILM"]
    boundary = ["*NSET,NSET=FILMZ"] + [",".join(map(str, floating[i:i + 16])) for i in range(0, len(floating), 16)]
    return Film(model=model, boundary=boundary + ["*BOUNDARY", "FILMZ,3,3"], loads=loads)
