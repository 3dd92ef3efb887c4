"""Write the CalculiX input deck of a layer jamming stack on any support: one brick mesh per layer, frictional
contact.

The plane-stress beam of width b is modelled as a slab of thickness t (`model_thickness`, one element across,
u_z = 0 on the face z = 0, the other face free, so σ_zz ≈ 0; with `out_of_plane = "held"` u_z = 0 on every node and
E, ν mapped to the plane-stress response, `slab_constants`). E, p, the contact penalty and the stick slope are
multiplied by b/t so that forces per unit length along the beam are those of the real width; the tip force is
kept. E, the penalty and the stick slope are further multiplied by `stiffness_scale` k with p and F kept, so
the model's displacements and rotations are k times smaller; the parser multiplies displacements back by k.
Stresses in the model are b/t times the real ones. Units: mm, N, MPa.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import schedule
from ..errors import InputError
from ..problem import Problem
from .film import film as end_film
from .options import FeaOptions

#: brick faces (ccx numbering for C3D8 with nodes 1–4 at z = 0, 5–8 at z = t, counter-clockwise in x–y)
FACE_BOTTOM, FACE_TOP = 3, 5
#: brick faces at x = x_i (left) and x = x_(i+1) (right)
FACE_LEFT, FACE_RIGHT = 6, 4


@dataclass(frozen=True)
class Leg:
    """One ccx step of the tip-force ramp: total time t0 → t1 (s of solver time), load factor a0 → a1."""

    t0: float
    t1: float
    a0: float
    a1: float

    def load_factor(self, t: float) -> float:
        return self.a0 + (self.a1 - self.a0) * (t - self.t0) / (self.t1 - self.t0)


@dataclass
class Deck:
    """A written deck and what the parser needs to read its output back.

    `x` (mm): node positions along the beam; `column_nodes[i]`: ids of the z = 0 nodes at x[i] (all layers);
    `tip_nodes`: ids of the nodes loaded by the tip force; `profile_elements[station]`: (element ids from
    bottom to top, their y-range (mm), x-range (mm)); `legs`: the load steps after the pressure step (whose
    total time runs 0 → 1); `length_scale`: real/model displacement; `stress_scale`: real/model stress;
    `slave_nodes`: contact slave node id -> (interface index from the bottom, column index along x);
    `whole_columns[i]`: every node (all layers, both slab faces) at x[i]; `large`: NLGEOM steps;
    `cell_force`: with displacement control, the y force (model N) of the point load at load factor 1 (the load
    factor of an increment is the load cell's reaction divided by it); 0 under force control; `rollers`: the
    stack rests on rigid rollers through contact (`roller_blocks`), the deflection is against them.
    """

    text: str
    x: np.ndarray
    column_nodes: list[list[int]]
    tip_nodes: list[int]
    profile_elements: dict[float, tuple[list[int], np.ndarray, tuple[float, float]]]
    legs: list[Leg]
    length_scale: float
    stress_scale: float
    friction: float
    pressure_model: float
    slave_nodes: dict[int, tuple[int, int]] = field(default_factory=dict)
    whole_columns: list[list[int]] = field(default_factory=list)
    large: bool = False
    cell_force: float = 0.0
    rollers: bool = False

    def load_factor(self, time: float) -> float | None:
        """Load factor at ccx total time `time`; None inside the pressure step (time < 1)."""
        if time < 1 - 1e-9:
            return None
        for leg in self.legs:
            if time <= leg.t1 + 1e-9:
                return leg.load_factor(time)
        return self.legs[-1].a1


def legs_of(problem: Problem) -> list[Leg]:
    """The load path as ccx steps: `schedule.legs` (every path vertex and requested level), solver time
    running from 1 (the end of the pressure step) by |Δ load factor| per step."""
    out, t = [], 1.0
    for a0, a1 in schedule.legs(problem):
        out.append(Leg(t, t + abs(a1 - a0), a0, a1))
        t += abs(a1 - a0)
    return out


def is_symmetric(problem: Problem) -> bool:
    """Two supports (always centred) and point forces that mirror each other about s = L/2."""
    length = problem.beam.length
    here = sorted((p.at, p.force[1]) for p in problem.point_loads)
    mirrored = sorted((length - p.at, p.force[1]) for p in problem.point_loads)
    return not problem.support.cantilevered and all(
        abs(a[0] - b[0]) <= 1e-9 * length and math.isclose(a[1], b[1], rel_tol=1e-12)
        for a, b in zip(here, mirrored, strict=True))


def stations_along(problem: Problem, mesh_size: float) -> np.ndarray:
    """Node columns (mm): every support, point load, s = 0, L (and L/2 for a two-support beam), with
    elements of at most `mesh_size` between them."""
    length = problem.beam.length
    marks = {0.0, length, *problem.support.ends(problem.beam), *(p.at for p in problem.point_loads)}
    if not problem.support.cantilevered:
        marks.add(length / 2)
    marks = sorted(marks)
    points = [marks[0]]
    for a, b in zip(marks[:-1], marks[1:], strict=True):
        if b - a <= 1e-9 * length:
            continue
        count = max(1, math.ceil((b - a) / mesh_size - 1e-9))
        points.extend(np.linspace(a, b, count + 1)[1:])
    return np.array(points)


def write(problem: Problem, options: FeaOptions) -> Deck:
    """The ccx deck of `problem` (a straight stack on any support, y point forces) under `options`."""
    beam = problem.beam
    n, ny = beam.layers, options.elements_per_layer
    xs = stations_along(problem, options.mesh_size)
    nx = len(xs) - 1
    delta = beam.layer_thickness
    t = options.model_thickness
    width_scale = beam.width / t
    large = options.geometry == "large"
    k = 1.0 if large else options.stiffness_scale  # NLGEOM needs the real rotations
    step = "*STEP,NLGEOM,INC=10000" if large else "*STEP,INC=10000"
    ys_layer = np.linspace(0.0, delta, ny + 1)
    per_layer = 2 * (nx + 1) * (ny + 1)

    def node(layer: int, i: int, j: int, z: int) -> int:
        return 1 + layer * per_layer + (z * (ny + 1) + j) * (nx + 1) + i

    def element(layer: int, i: int, j: int) -> int:
        return 1 + layer * nx * ny + j * nx + i

    def column(s: float) -> int:
        return int(np.argmin(np.abs(xs - s)))

    def whole(i: int) -> list[int]:
        return [node(layer, i, j, z) for layer in range(n) for j in range(ny + 1) for z in (0, 1)]

    def bottom_face(i: int) -> list[int]:
        return [node(0, i, 0, z) for z in (0, 1)]

    def top_face(i: int) -> list[int]:
        return [node(n - 1, i, ny, z) for z in (0, 1)]

    out: list[str] = ["*HEADING", f"layerjam calculix model: {n} layers, {nx} x {ny} elements per layer", "*NODE"]
    for layer in range(n):
        y0 = -beam.height / 2 + layer * delta
        for z in (0, 1):
            for j in range(ny + 1):
                y = y0 + ys_layer[j]
                out.extend(f"{node(layer, i, j, z)},{xs[i]:.12g},{y:.12g},{z * t:.12g}" for i in range(nx + 1))
    for layer in range(n):
        out.append(f"*ELEMENT,TYPE={options.element_type},ELSET=L{layer + 1}")
        for j in range(ny):
            for i in range(nx):
                ids = [node(layer, i, j, 0), node(layer, i + 1, j, 0), node(layer, i + 1, j + 1, 0),
                       node(layer, i, j + 1, 0), node(layer, i, j, 1), node(layer, i + 1, j, 1),
                       node(layer, i + 1, j + 1, 1), node(layer, i, j + 1, 1)]
                out.append(f"{element(layer, i, j)}," + ",".join(map(str, ids)))
    out.append("*ELSET,ELSET=EALL")
    out.extend(f"L{layer + 1}" for layer in range(n))

    held_x, held_y, means = _holds(problem, column, whole, bottom_face, lambda i, layer: node(layer, i, 0, 0))
    rollers = large and not problem.support.cantilevered  # the stack slides over rigid rollers (contact)
    if rollers:
        held_y, means = [], []
    seated = sorted(set(held_y) & {nid for c in problem.support.constraints(beam) for nid in bottom_face(column(c.s))})
    tip = whole(nx)
    face0 = [node(layer, i, j, 0) for layer in range(n) for j in range(ny + 1) for i in range(nx + 1)]
    held_z = options.out_of_plane == "held"  # u_z held on the face z = t too: a 2D model
    face1 = [node(layer, i, j, 1) for layer in range(n) for j in range(ny + 1) for i in range(nx + 1)] if held_z else []
    out += (_nset("HOLDX", held_x) + _nset("SEAT", seated) + _nset("HOLDY", held_y) + _nset("TIP", tip)
            + _nset("ZFACE", face0) + _nset("ZBACK", face1))

    for layer in range(n):
        out.append(f"*SURFACE,NAME=TOP{layer + 1},TYPE=ELEMENT")
        out.extend(f"{element(layer, i, ny - 1)},S{FACE_TOP}" for i in range(nx))
        out.append(f"*SURFACE,NAME=BOT{layer + 1},TYPE=ELEMENT")
        out.extend(f"{element(layer, i, 0)},S{FACE_BOTTOM}" for i in range(nx))

    for ids in means:  # a roller shared by all sheets: the column's mean u_y held, equal reactions on its nodes
        terms = [f"{nid},2,1" for nid in ids]
        out += ["*EQUATION", str(len(terms))] + [",".join(terms[i:i + 4]) for i in range(0, len(terms), 4)]

    if rollers:  # rigid frictionless rollers under the bottom face, contact with the bottom sheet
        out += roller_blocks([xs[column(s)] for s in problem.support.ends(beam)], -beam.height / 2,
                             beam.layer_thickness, t, n * per_layer + 3, n * nx * ny + 2)
    e_model = beam.youngs_modulus * width_scale * k
    stiff = beam.youngs_modulus / delta * width_scale * k
    e_slab, nu_slab = slab_constants(e_model, options.poisson, options.out_of_plane)
    out += ["*MATERIAL,NAME=SHEET", "*ELASTIC", f"{e_slab:.12g},{nu_slab:.12g}",
            "*SOLID SECTION,ELSET=EALL,MATERIAL=SHEET"]
    out += ["*SOLID SECTION,ELSET=ROLLERS,MATERIAL=SHEET"] if rollers else []
    pressure_model = problem.pressure * width_scale
    out += ["*SURFACE INTERACTION,NAME=INTERLAYER", "*SURFACE BEHAVIOR,PRESSURE-OVERCLOSURE=LINEAR",
            f"{options.penalty * stiff:.12g},{1e-6 * pressure_model:.12g}"]
    if beam.friction > 0:
        out += ["*FRICTION", f"{beam.friction:.12g},{options.stick_slope * stiff:.12g}"]
    kind = "NODE TO SURFACE" if options.contact == "node-to-surface" else "SURFACE TO SURFACE"
    for layer in range(n - 1):
        out += [f"*CONTACT PAIR,INTERACTION=INTERLAYER,TYPE={kind}", f"BOT{layer + 2},TOP{layer + 1}"]
    if rollers:  # frictionless: no *FRICTION card
        out += ["*SURFACE INTERACTION,NAME=ROLLER", "*SURFACE BEHAVIOR,PRESSURE-OVERCLOSURE=LINEAR",
                f"{options.penalty * stiff:.12g},{1e-6 * pressure_model:.12g}",
                "*CONTACT PAIR,INTERACTION=ROLLER,TYPE=NODE TO SURFACE", "ROLLERTOP,BOT1"]
    out += ["*BOUNDARY"] + (["HOLDX,1,1"] if held_x else []) + (["SEAT,2,2"] if seated else []) + ["ZFACE,3,3"]
    out += ["ROLLERNODES,1,3"] if rollers else []
    out += ["ZBACK,3,3"] if held_z else []

    stations = sorted(set(problem.stations))
    profile_elements = {}
    element_sets = []
    for s in stations:
        i = min(nx - 1, int(np.searchsorted(xs, s, side="right")) - 1)
        ids = [element(layer, i, j) for layer in range(n) for j in range(ny)]
        yr = np.array([(-beam.height / 2 + layer * delta + ys_layer[j], -beam.height / 2 + layer * delta
                        + ys_layer[j + 1]) for layer in range(n) for j in range(ny)])
        profile_elements[s] = (ids, yr, (float(xs[i]), float(xs[i + 1])))
        element_sets.extend(ids)
    if element_sets:
        out += ["*ELSET,ELSET=PROFILE"] + _lines(sorted(set(element_sets)))

    # step 1: vacuum pressure on the outer faces, held afterwards
    out += [step, "*STATIC", "0.25,1.0,1e-6,0.25", "*DLOAD"]
    out.extend(f"{element(0, i, 0)},P{FACE_BOTTOM},{pressure_model:.12g}" for i in range(nx))
    out.extend(f"{element(n - 1, i, ny - 1)},P{FACE_TOP},{pressure_model:.12g}" for i in range(nx))
    if large:  # the bag presses the free ends too: a hydrostatic vacuum (see docs/fea.md, NLGEOM)
        free_ends = [(0, FACE_LEFT)] if 0 not in {round(c.s, 9) for c in problem.support.constraints(beam)} else []
        if rollers:  # both ends free: each sheet's end faces pressed
            free_ends = [(0, FACE_LEFT), (nx - 1, FACE_RIGHT)]
        elif options.free_end == "film":  # the film over the stepped tip (fea/film.py)
            corners = [([node(layer, nx, 0, z) for z in (0, 1)], [node(layer, nx, ny, z) for z in (0, 1)])
                       for layer in range(n)]
            heights = [(-beam.height / 2 + layer * delta, -beam.height / 2 + (layer + 1) * delta) for layer in range(n)]
            outer = [f"{element(layer, nx - 1, j)},P{FACE_RIGHT}" for layer in sorted({0, n - 1}) for j in range(ny)]
            outer += outer if n == 1 else []  # one sheet: both halves on its end face
            cover = end_film(corners, float(xs[-1]), heights, delta, t, pressure_model, n * per_layer + 3,
                             n * nx * ny + 2, outer, held_z=held_z)
            at = out.index("*MATERIAL,NAME=SHEET")
            out[at:at] = cover.model
            at = out.index("ZFACE,3,3") + 1
            out[at:at] = cover.boundary
            out.extend(cover.loads)
        else:
            free_ends += [(nx - 1, FACE_RIGHT)]
        out.extend(f"{element(layer, i, j)},P{face},{pressure_model:.12g}" for i, face in free_ends
                   for layer in range(n) for j in range(ny))
    out += _outputs(element_sets) + ["*END STEP"]

    # point forces (y only): shared by every node of their column, or on the top sheet's top face
    nodal: dict[int, float] = {}
    loaded: list[int] = []
    for point in problem.point_loads:
        i = column(point.at)
        loaded = top_face(i) if problem.support.load_transfer == "surface" else whole(i)
        for nid in loaded:
            nodal[nid] = nodal.get(nid, 0.0) + point.force[1] / len(loaded)
    displacement = options.control == "displacement"
    if displacement:  # a load cell: the column's mean u_y follows a driver through a stiff spring
        cell_force = problem.point_loads[0].force[1]
        drive = math.copysign(target_deflection(problem, options) / k, cell_force)
        out[out.index("*MATERIAL,NAME=SHEET"):out.index("*MATERIAL,NAME=SHEET")] = _load_cell(
            loaded, n * per_layer + 1, n * nx * ny + 1, 1e3 * e_model * t * beam.height**3 / beam.length**3)
    legs = legs_of(problem)
    for number, leg in enumerate(legs):
        span = leg.t1 - leg.t0
        inc = min(options.max_increment, span)
        first = inc
        if displacement:  # first increment a tenth of the largest: an increment before the first slip
            inc = min(displacement_increment(problem, options), span)  # solver time = fraction of the target
            first = inc / 10 if number == 0 else inc
        out += [step, "*STATIC", f"{first:.12g},{span:.12g},{1e-6 * span:.6g},{inc:.12g}"]
        out += ["*BOUNDARY,FIXED", "HOLDY,2,2"] if number == 0 and held_y != seated else []
        if displacement:
            out += ["*BOUNDARY", f"DRIVER,2,2,{drive * leg.a1:.12g}", "*NODE PRINT,NSET=DRIVER", "RF"]
        else:
            out += ["*CLOAD"]
            out.extend(f"{nid},2,{fy * leg.a1:.12g}" for nid, fy in nodal.items())
        out += _outputs(element_sets) + ["*END STEP"]

    return Deck(text="\n".join(out) + "\n", x=xs, column_nodes=[[node(layer, i, j, 0) for layer in range(n)
                                                                  for j in range(ny + 1)] for i in range(nx + 1)],
                tip_nodes=tip, profile_elements=profile_elements, legs=legs, length_scale=k,
                stress_scale=1 / width_scale, friction=beam.friction, pressure_model=pressure_model,
                slave_nodes={node(layer + 1, i, 0, z): (layer, i) for layer in range(n - 1) for i in range(nx + 1)
                             for z in (0, 1)},
                whole_columns=[whole(i) for i in range(nx + 1)], large=large,
                cell_force=cell_force if displacement else 0.0, rollers=rollers)


def slab_constants(youngs_modulus: float, poisson: float, out_of_plane: str) -> tuple[float, float]:
    """E (MPa) and ν of the slab's material: as given with the face z = t free (σ_zz ≈ 0, plane stress); with u_z
    held on every node (plane strain) E(1 + 2ν)/(1 + ν)² and ν/(1 + ν), whose in-plane response is the plane-stress
    response of E and ν exactly (the standard plane-stress/plane-strain equivalence)."""
    if out_of_plane == "held":
        return youngs_modulus * (1 + 2 * poisson) / (1 + poisson)**2, poisson / (1 + poisson)
    return youngs_modulus, poisson


def free_deflection(problem: Problem) -> float | None:
    """The n free sheets' small-deflection load-point deflection (mm) at the largest load of the path:
    cantilever F·L³/(3EI), three-point bending F·S³/(48EI), I = n·b·δ³/12; None for other supports."""
    beam, support = problem.beam, problem.support
    force = abs(problem.point_loads[0].force[1]) * max(abs(a) for a in problem.path)
    rigidity = beam.youngs_modulus * beam.layers * beam.width * beam.layer_thickness**3 / 12
    if support.cantilevered:
        return force * beam.length**3 / (3 * rigidity)
    if len(support.noses(beam)) == 1 and support.statically_determinate:  # three-point bending
        return force * support.span_of(beam)**3 / (48 * rigidity)
    return None


def target_deflection(problem: Problem, options: FeaOptions) -> float:
    """Load-point deflection (mm) prescribed at load factor 1 under displacement control: `target_deflection`,
    else `free_deflection`, at most 0.9 L in large geometry."""
    if options.target_deflection > 0:
        return options.target_deflection
    free = free_deflection(problem)
    if free is None:
        raise InputError("solver.target_deflection", f"give the load-point deflection (mm) to prescribe for "
                         f"support.type = '{problem.support.type}' (automatic for the cantilever and three-point "
                         "bending)")
    return min(free, 0.9 * problem.beam.length) if options.geometry == "large" else free


def displacement_increment(problem: Problem, options: FeaOptions) -> float:
    """Largest increment of the prescribed deflection, as a fraction of `target_deflection`: `max_increment`
    times the stuck stack's deflection at the full load (the free sheets' over n²), i.e. the deflection steps
    of force control while the stack is jammed, kept past slip."""
    free = free_deflection(problem) or target_deflection(problem, options) * problem.beam.layers
    return min(1.0, options.max_increment * free / problem.beam.layers**2 / target_deflection(problem, options))


def _load_cell(column: list[int], node_id: int, element_id: int, stiffness: float) -> list[str]:
    """A reference node whose u_y is the mean u_y of `column` (one equation: equal forces on the column's
    nodes, the mirror of a shared point force), joined in y to a driver node by a spring (SPRING2) of
    `stiffness` (N/mm; its compliance does not enter: the deflection is read at the column, the load is the
    driver's reaction, set DRIVER)."""
    ref, driver = node_id, node_id + 1
    terms = [f"{nid},2,1" for nid in column] + [f"{ref},2,{-len(column)}"]
    return (["*NODE", f"{ref},0,0,0", f"{driver},0,0,0", "*NSET,NSET=DRIVER", str(driver), "*EQUATION",
             str(len(terms))] + [",".join(terms[i:i + 4]) for i in range(0, len(terms), 4)]
            + ["*ELEMENT,TYPE=SPRING2,ELSET=CELL", f"{element_id},{ref},{driver}", "*SPRING,ELSET=CELL", "2,2",
               f"{stiffness:.6e}", "*BOUNDARY", f"{ref},1,1", f"{ref},3,3", f"{driver},1,1", f"{driver},3,3"])


def roller_blocks(positions: list[float], bottom: float, size: float, t: float, first_node: int,
                  first_element: int) -> list[str]:
    """Rigid frictionless rollers (every node held): under each support x (mm) a tent of two bricks whose apex
    line touches the stack's bottom face y = `bottom` (mm) and whose roofs slope at 45° over `size` mm on each
    side, so only the apex nodes can touch a stack turned by less than 45°. Node set ROLLERNODES, element set
    ROLLERS, the roofs as surface ROLLERTOP (the slave side of the roller contact, the stack's bottom face the
    master: the apex slides along it)."""
    nodes, elements, roofs = ["*NODE,NSET=ROLLERNODES"], ["*ELEMENT,TYPE=C3D8,ELSET=ROLLERS"], []
    number, element = first_node, first_element
    for x in positions:
        grid = [(x - size, bottom - 2 * size), (x, bottom - 2 * size), (x + size, bottom - 2 * size),
                (x - size, bottom - size), (x, bottom), (x + size, bottom - size)]
        ids = {}
        for z in (0, 1):
            for k, (gx, gy) in enumerate(grid):
                ids[k, z] = number
                nodes.append(f"{number},{gx:.12g},{gy:.12g},{z * t:.12g}")
                number += 1
        for quad in ((0, 1, 4, 3), (1, 2, 5, 4)):  # counter-clockwise, the roof the face S5 (nodes 3–4)
            elements.append(f"{element}," + ",".join(str(ids[k, z]) for z in (0, 1) for k in quad))
            roofs.append(f"{element},S{FACE_TOP}")
            element += 1
    return nodes + elements + ["*SURFACE,NAME=ROLLERTOP,TYPE=ELEMENT"] + roofs


def _holds(problem: Problem, column, whole, bottom_face, sheet_node) -> tuple[list[int], list[int], list[list[int]]]:
    """Node ids held in x, node ids held in y, and the node columns whose mean u_y is held, from
    `problem.support.constraints`.

    A clamp (u or theta held) holds u_x and u_y of the whole column (the deck seats it on its bottom face while
    the vacuum presses the stack and freezes the rest in y after that step: the vacuum presses the clamped
    part too, no further squeeze). A roller shared by all sheets ('all') holds the mean u_y of its column: one
    constraint whose reaction is equal on every node, i.e. shared equally by the sheets, the exact mirror of a
    cantilever's shared tip force. A roller on the bottom sheet ('bottom', load_transfer = 'surface') holds u_y
    of the bottom sheet's bottom-face nodes. Without any x hold the rigid x modes of the sheets are removed where
    that carries no force: the whole mid-span column of a symmetric problem (u_x = 0 there by symmetry);
    otherwise one node of each sheet at mid-span if μ = 0 (a frictionless sheet carries no axial force), one
    node of the bottom sheet if μ > 0 (the loads have no x resultant).
    """
    beam = problem.beam
    held_x: list[int] = []
    held_y: list[int] = []
    means: list[list[int]] = []
    for c in problem.support.constraints(beam):
        i = column(c.s)
        clamp = "u" in c.dofs or "theta" in c.dofs
        if clamp:
            held_x += whole(i)
        if "w" in c.dofs and (clamp or c.sheets != "all"):
            held_y += whole(i) if c.sheets == "all" else bottom_face(i)
        elif "w" in c.dofs:
            means.append(whole(i))
    if not held_x:
        mid = column(beam.length / 2)
        if is_symmetric(problem):
            held_x = whole(mid)
        else:
            held_x = [sheet_node(mid, layer) for layer in range(beam.layers if beam.friction == 0 else 1)]
    return sorted(set(held_x)), sorted(set(held_y)), means


def _outputs(element_sets: list[int]) -> list[str]:
    out = ["*NODE PRINT,NSET=ZFACE", "U", "*NODE PRINT,NSET=TIP", "U", "*CONTACT PRINT", "CSTR"]
    if element_sets:
        out += ["*EL PRINT,ELSET=PROFILE", "S"]
    return out


def _nset(name: str, ids: list[int]) -> list[str]:
    return [f"*NSET,NSET={name}"] + _lines(ids) if ids else []


def _lines(ids: list[int], per_line: int = 16) -> list[str]:
    return [",".join(map(str, ids[i:i + per_line])) for i in range(0, len(ids), per_line)]
