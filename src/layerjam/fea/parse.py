"""Read ccx's .dat output back into the shared Result pieces (real units: mm, MPa).

The deck prints, at every converged increment, U of the z = 0 face (set ZFACE) and of the tip nodes (TIP),
the contact stresses of every slave node (CSTR: pressure and two tangential tractions) and, where profiles
are asked for, the stresses at the integration points of the elements at the stations (set PROFILE).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING, Profile
from .deck import Deck

_HEADER = re.compile(r"^\s*(displacements|forces|contact stress|stresses)\b.*\band time\s+(\S+)\s*$")
_SET = re.compile(r"\bfor set (\S+)")
#: a slave node slips when its traction ratio |τ|/(μ·p_c) reaches this value
SLIP_RATIO = 0.99
#: contact pressures below this fraction of the applied pressure are left out of the friction check
PRESSURE_FLOOR = 1e-2
_GAUSS = 1 / math.sqrt(3)


@dataclass
class Block:
    """One table of the .dat file: kind ('U', 'RF', 'CSTR' or 'S'), node/element set, total time, rows."""

    kind: str
    name: str
    time: float
    rows: np.ndarray


@dataclass
class Increment:
    """Everything printed at one converged increment (ccx total time `time`)."""

    time: float
    u: dict[str, np.ndarray]
    cstr: np.ndarray | None
    stress: np.ndarray | None
    rf: dict[str, np.ndarray] = field(default_factory=dict)


def read_dat(text: str) -> list[Block]:
    """Split a ccx .dat file into its tables."""
    blocks: list[Block] = []
    kind = name = None
    time = 0.0
    rows: list[list[float]] = []

    def close():
        if kind is not None:
            width = max((len(r) for r in rows), default=0)
            blocks.append(Block(kind, name or "", time, np.array(rows, dtype=float).reshape(len(rows), width)))

    for line in text.splitlines():
        match = _HEADER.match(line)
        if match:
            close()
            kind = {"displacements": "U", "forces": "RF", "contact stress": "CSTR", "stresses": "S"}[match.group(1)]
            named = _SET.search(line)
            name, time, rows = named.group(1).upper() if named else "", float(match.group(2)), []
        elif kind is not None and line.strip():
            try:
                rows.append([float(v) for v in line.split()])
            except ValueError:
                close()
                kind = None
    close()
    return blocks


def increments(blocks: list[Block]) -> list[Increment]:
    """Group tables by increment (same total time, in file order)."""
    out: list[Increment] = []
    for block in blocks:
        if not out or abs(out[-1].time - block.time) > 1e-12 * max(1.0, abs(block.time)):
            out.append(Increment(block.time, {}, None, None))
        inc = out[-1]
        if block.kind == "U":
            inc.u[block.name] = block.rows
        elif block.kind == "RF":
            inc.rf[block.name] = block.rows
        elif block.kind == "CSTR":
            inc.cstr = block.rows
        else:
            inc.stress = block.rows
    return out


@dataclass
class Parsed:
    """The curve, fields along s and friction checks of one run (real units)."""

    load_factor: np.ndarray
    tip_dx: np.ndarray
    tip_dy: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    state: np.ndarray
    friction_ratio: np.ndarray
    slip_fraction: np.ndarray
    profiles: list[Profile]
    first_slip: float = math.nan
    pressure: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))


def parse(text: str, deck: Deck, profile_load_factors: tuple[float, ...] = ()) -> Parsed:
    """Turn the .dat text of a run of `deck` into load factors, tip displacements, fields and profiles.

    The first kept increment is the end of the pressure step (load factor 0); increments inside the
    pressure step are dropped. Under displacement control the load factor is the load cell's reaction
    (set DRIVER) divided by `deck.cell_force`.
    """
    incs = [inc for inc in increments(read_dat(text)) if deck.load_factor(inc.time) is not None]
    k = deck.length_scale
    lf, dx, dy, xs, ys, ratio, states, fractions, profiles = [], [], [], [], [], [], [], [], []
    pressures = []
    ids_by_column = deck.column_nodes
    for step, inc in enumerate(incs):
        a = deck.load_factor(inc.time)
        if deck.cell_force and step > 0:
            a = float(inc.rf["DRIVER"][:, 2].sum()) / deck.cell_force
        lf.append(a)
        tip = _by_id(inc.u.get("TIP"), deck.tip_nodes)
        face = inc.u.get("ZFACE")
        table = dict(zip(face[:, 0].astype(int), face[:, 1:3], strict=True)) if face is not None else {}
        columns = np.array([np.mean([table[i] for i in ids], axis=0) if table else (np.nan, np.nan)
                            for ids in ids_by_column])
        if step == 0:  # displacements count from the pressed, unloaded stack (end of the vacuum step)
            tip0, columns0 = tip.mean(axis=0), columns
        dx.append(k * (tip[:, 0].mean() - tip0[0]))
        dy.append(k * (tip[:, 1].mean() - tip0[1]))
        xs.append(deck.x + k * (columns[:, 0] - columns0[:, 0]))
        ys.append(k * (columns[:, 1] - columns0[:, 1]))
        pressures.append(contact_pressure(inc.cstr, deck))
        r, slipping = _friction(inc.cstr, deck)
        ratio.append(r)
        fractions.append(slipping.mean(axis=1) if slipping.size else np.zeros(0))
        states.append(_state(slipping, len(deck.x)))
        if inc.stress is not None and any(abs(a - m) <= 1e-9 for m in profile_load_factors):
            profiles += _profiles(step, a, inc.stress, deck)
    y = np.array(ys)
    if deck.large and len(y):  # tangent angle of the deformed centre line
        theta = np.arctan2(np.gradient(y, deck.x, axis=1), np.gradient(np.array(xs), deck.x, axis=1))
    else:  # small rotations
        theta = np.gradient(y, deck.x, axis=1) if len(y) else y
    first = first_slip(incs, np.array(lf), [bool(np.any(s != FULL_JAMMING)) for s in states], deck)
    return Parsed(load_factor=np.array(lf), tip_dx=np.array(dx), tip_dy=np.array(dy), x=np.array(xs), y=y,
                  theta=theta, state=np.array(states, dtype=np.int8),
                  friction_ratio=np.array(ratio), slip_fraction=np.array(fractions), profiles=profiles,
                  first_slip=first, pressure=np.array(pressures))


def cut(parsed: Parsed, end: float) -> Parsed:
    """The displacement-controlled curve up to the first increment whose load factor reaches `end`, its last
    state interpolated linearly to land on `end` (displacements and fields; slip states and the friction
    ratio of the increment past it). Unchanged if `end` is not reached."""
    lf = parsed.load_factor
    past = np.flatnonzero(np.sign(end) * (lf - end) >= -1e-12)
    if not past.size or past[0] == 0:
        return parsed
    j = int(past[0])
    w = (end - lf[j - 1]) / (lf[j] - lf[j - 1])

    def landed(values: np.ndarray) -> np.ndarray:
        out = values[:j + 1].copy()
        out[j] = values[j - 1] + w * (values[j] - values[j - 1])
        return out

    return Parsed(load_factor=landed(lf), tip_dx=landed(parsed.tip_dx), tip_dy=landed(parsed.tip_dy),
                  x=landed(parsed.x), y=landed(parsed.y), theta=landed(parsed.theta), state=parsed.state[:j + 1],
                  friction_ratio=parsed.friction_ratio[:j + 1], slip_fraction=parsed.slip_fraction[:j + 1],
                  profiles=[pr for pr in parsed.profiles if pr.step < j], first_slip=parsed.first_slip,
                  pressure=parsed.pressure[:j + 1])


class LoadWatch:
    """`runner.run`'s watch under displacement control: the .dat offset where the increment after the first one
    whose load factor (the DRIVER reaction over `cell_force`) reaches `end` begins, i.e. ccx is stopped once the
    curve has reached the end of the path and that increment is written whole (the reaction is printed first in
    each increment). Lines come in order, in chunks of whole lines."""

    def __init__(self, cell_force: float, end: float):
        self.cell_force, self.end = cell_force, end
        self.offset, self.block, self.time, self.reached = 0, "", 0.0, None

    def __call__(self, lines: str) -> int | None:
        at = self.offset
        self.offset += len(lines)
        for line in lines.splitlines(keepends=True):
            match = _HEADER.match(line)
            if match:
                time = float(match.group(2))
                if self.reached is not None and time > self.reached * (1 + 1e-12):
                    return at
                named = _SET.search(line)
                self.block = "RF" if match.group(1) == "forces" and named and named.group(1).upper() == "DRIVER" \
                    else ""
                self.time = time
            elif self.block == "RF" and line.split():
                a = float(line.split()[2]) / self.cell_force
                if self.reached is None and np.sign(self.end) * (a - self.end) >= -1e-12 and self.time > 1:
                    self.reached = self.time
                self.block = ""
            at += len(line)
        return None


def first_slip(incs: list[Increment], load_factor: np.ndarray, slipped: list[bool], deck: Deck) -> float:
    """Load factor at which the first slave node slips (0 for μ = 0; NaN if no increment before slip).

    Before slip the response is linear in the load factor a from the unloaded state (a = 0, after the
    pressure step): the traction vector τ(a) = τ0 + (a/a_k)(τ_k − τ0) and the contact pressure
    p(a) = p0 + (a/a_k)(p_k − p0), taken from the last increment k of the first branch where no node slips
    along the beam. A node slips where |τ(a)| = μ·p(a), a quadratic in a; the answer is the smallest positive
    root over the nodes. τ is the traction along the beam (ccx's first tangential direction): the second,
    out of plane, is the slab's Poisson artefact (largest on the free face z = t at a clamp, where the sheets
    cannot slip along x).
    """
    if deck.friction == 0:
        return 0.0
    if len(incs) < 2 or incs[0].cstr is None:
        return math.nan
    sense = np.sign(load_factor[1]) if load_factor[1] != 0 else 1.0
    branch = 1
    while branch + 1 < len(load_factor) and sense * (load_factor[branch + 1] - load_factor[branch]) > 0:
        branch += 1
    stuck = [k for k in range(1, branch + 1) if not slipped[k] and incs[k].cstr is not None]
    if not stuck:
        return math.nan
    k = stuck[-1]
    base = {int(r[0]): r[1:4] for r in incs[0].cstr}
    rows = [(base[int(r[0])], r[1:4]) for r in incs[k].cstr if int(r[0]) in base]
    if not rows:
        return math.nan
    v0, vk = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    mu = deck.friction
    p0, c = v0[:, 0], vk[:, 0] - v0[:, 0]
    t0, d = v0[:, 1:2], vk[:, 1:2] - v0[:, 1:2]  # the traction along the beam only (see the docstring)
    qa = (d * d).sum(axis=1) - mu**2 * c**2  # |t0 + x·d|² = μ²(p0 + x·c)², x = a/a_k
    qb = 2 * ((t0 * d).sum(axis=1) - mu**2 * p0 * c)
    qc = (t0 * t0).sum(axis=1) - mu**2 * p0**2
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = np.sqrt(np.where(qb**2 - 4 * qa * qc >= 0, qb**2 - 4 * qa * qc, np.nan))
        roots = np.concatenate([(-qb + disc) / (2 * qa), (-qb - disc) / (2 * qa)])
    active = np.concatenate([p0, p0]) > PRESSURE_FLOOR * deck.pressure_model
    roots = roots[active & np.isfinite(roots) & (roots > 0)]
    return float(load_factor[k] * roots.min()) if roots.size else math.nan


def contact_pressure(cstr: np.ndarray | None, deck: Deck) -> np.ndarray:
    """Contact pressure (real MPa) of every interface (from the bottom) at every node column along the beam, the
    mean of the slave nodes on the two slab faces; a slave node that ccx does not list is out of contact (0)."""
    interfaces = 1 + max((i for i, _ in deck.slave_nodes.values()), default=-1)
    total = np.zeros((interfaces, len(deck.x)))
    count = np.zeros_like(total)
    for where in deck.slave_nodes.values():
        count[where] += 1
    if cstr is not None:
        for nid, press in zip(cstr[:, 0].astype(int), cstr[:, 1], strict=True):
            where = deck.slave_nodes.get(nid)
            if where is not None:
                total[where] += press
    return total / np.maximum(count, 1) * deck.stress_scale


def _by_id(rows: np.ndarray | None, ids: list[int]) -> np.ndarray:
    if rows is None:
        return np.full((1, 3), np.nan)
    wanted = set(ids)
    return rows[[int(i) in wanted for i in rows[:, 0]]][:, 1:4]


def _friction(cstr: np.ndarray | None, deck: Deck) -> tuple[float, np.ndarray]:
    """Largest |τ|/(μ·p_c) over slave nodes in contact (τ the whole traction vector, the law ccx enforces) and
    the (interface, column) map of slip along the beam (|τ_x|/(μ·p_c) ≥ SLIP_RATIO; the out-of-plane part is
    the slab's Poisson artefact, see `first_slip`)."""
    interfaces = 1 + max((i for i, _ in deck.slave_nodes.values()), default=-1)
    slipping = np.zeros((interfaces, len(deck.x)), dtype=bool)
    if cstr is None or cstr.size == 0:
        return math.nan, slipping
    press = cstr[:, 1]
    active = press > PRESSURE_FLOOR * deck.pressure_model
    if deck.friction == 0:  # frictionless: every node in contact slips, the ratio is undefined
        ratios = along = np.where(active, np.inf, 0.0)
    else:
        capacity = deck.friction * np.where(active, press, 1.0)
        ratios = np.where(active, np.hypot(cstr[:, 2], cstr[:, 3]) / capacity, 0.0)
        along = np.where(active, np.abs(cstr[:, 2]) / capacity, 0.0)
    for nid, r in zip(cstr[:, 0].astype(int), along, strict=True):
        where = deck.slave_nodes.get(nid)
        if where is not None and r >= SLIP_RATIO:
            slipping[where] = True
    return (math.nan if deck.friction == 0 else float(ratios.max(initial=0.0))), slipping


def _state(slipping: np.ndarray, columns: int) -> np.ndarray:
    """0 where no interface slips at a column, 2 where all do, 1 in between."""
    if slipping.size == 0:
        return np.zeros(columns, dtype=np.int8)
    count = slipping.sum(axis=0)
    return np.where(count == 0, FULL_JAMMING, np.where(count == slipping.shape[0], FULL_SLIPPING,
                                                        HALF_SLIPPING)).astype(np.int8)


def _profiles(step: int, load_factor: float, stress: np.ndarray, deck: Deck) -> list[Profile]:
    """σ_xx and τ_xy at the integration-point heights of the elements at each station, interpolated along x
    between the two Gauss columns of the element (mean over the slab's two Gauss planes)."""
    by_element: dict[int, np.ndarray] = {}
    for row in stress:
        by_element.setdefault(int(row[0]), np.zeros((8, 2)))[int(row[1]) - 1] = (row[2], row[5])
    out = []
    for s, (ids, yr, (x0, x1)) in deck.profile_elements.items():
        w = (s - (x0 + x1) / 2) / ((x1 - x0) / 2 * _GAUSS)  # −1, +1 at the Gauss columns
        ys, sig, tau = [], [], []
        for eid, (y0, y1) in zip(ids, yr, strict=True):
            # integration points: ξ fastest, then η, then ζ (ccx ordering of C3D8/C3D8I)
            v = by_element[eid].reshape(2, 2, 2, 2).mean(axis=0)  # (η, ξ, component)
            for j, eta in enumerate((-_GAUSS, _GAUSS)):
                ys.append((y0 + y1) / 2 + eta * (y1 - y0) / 2)
                lo, hi = v[j, 0], v[j, 1]
                val = (lo + hi) / 2 + w * (hi - lo) / 2
                sig.append(val[0] * deck.stress_scale)
                tau.append(-val[1] * deck.stress_scale)  # τ = −σ_xy has the sign of Q (MODEL-NOTES)
        out.append(Profile(step=step, s=float(s), load_factor=float(load_factor), y=np.array(ys),
                           tau=np.array(tau), sigma=np.array(sig)))
    return out
