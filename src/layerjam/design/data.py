"""Measured load–deflection curves from CSV files, in the core units N and mm.

Rules (docs/design.md): a header row; the force column is the one named `force` or `load` and the deflection
column `deflection` or `displacement` (case-insensitive), each optionally with a unit in the header —
`force [N]`, `load (kN)`, `deflection / mm`, `displacement_in` — converted with pint; no unit means N and mm.
`--columns force=NAME,deflection=NAME` names them explicitly. Of several columns with a recognised name, those
whose suffix is not a unit of the role (`load_factor` next to `load_N` in layerjam's own curve.csv) are not
candidates. An optional `test` (or `specimen`) column
separates repeated tests; each test's points stay in recorded order, so loading and unloading branches follow
the load path of the test.

Sign convention: force and deflection are taken positive in the direction of the case's tip force (a test
machine that reports a downward push and a downward deflection as positive numbers needs nothing). A test whose
force is negative at its largest magnitude has its force negated; a test whose deflection then points against
the force at that point (a y-up deflection) has its deflection negated. Both are reported.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..units import to_core

FORCE_NAMES = ("force", "load")
DEFLECTION_NAMES = ("deflection", "displacement")
TEST_NAMES = ("test", "specimen")
_HEADER = re.compile(r"^\s*(?P<name>[^\[\](/]*?)\s*(?:\[(?P<a>[^\]]*)\]|\((?P<b>[^)]*)\)|/\s*(?P<c>.+))?\s*$")


@dataclass(frozen=True, repr=False)
class Test:
    """One measured curve: force (N) and deflection (mm) in recorded order, and the CSV rows they came from."""

    name: str
    force: np.ndarray
    deflection: np.ndarray
    rows: np.ndarray

    def __repr__(self) -> str:
        peak = int(np.argmax(np.abs(self.force)))
        return (f"Test({self.name!r}, {self.force.size} points, peak {self.force[peak]:.4g} N at "
                f"{self.deflection[peak]:.4g} mm)")


@dataclass(frozen=True)
class Curve:
    """Measured curves of one case in a joint fit: `data` (a CSV path, a Measured or a mapping with force N and
    deflection mm), `case` the keys that differ from the fitted case in core units (e.g. {"pressure": 0.04}),
    `name` its label in figures and fit.json (default: from `case`, else the file name)."""

    data: object
    case: dict = field(default_factory=dict)
    name: str = ""


@dataclass(frozen=True, repr=False)
class Measured:
    """Measured curves of one or more tests, with where they came from and what was done to their signs."""

    tests: tuple[Test, ...]
    source: str = "<data>"
    columns: dict = field(default_factory=dict)  # role -> header
    units: dict = field(default_factory=dict)  # role -> unit as read ("" = core unit)
    notes: tuple[str, ...] = ()

    @property
    def points(self) -> int:
        return sum(len(t.force) for t in self.tests)

    def __repr__(self) -> str:
        return f"Measured({self.source!r}, {len(self.tests)} tests, {self.points} points, {len(self.notes)} notes)"


_OVERRIDE = re.compile(r"^\s*(?:(?P<table>[a-z_]+)\.)?(?P<key>[a-z_]+)\s*=")


def curve_spec(text: str, where: str = "--data") -> Curve:
    """A curve of a joint fit from the command line: `PATH` or `PATH:table.key=VALUE[,table.key=VALUE...]`, the
    keys as in the case file (`load.pressure=40kPa`, `beam.layers=12`) with units parsed by layerjam.units
    (a bare number is in the core unit: mm, MPa, N). A bad spec raises a one-line InputError."""
    from .params import KEYS, check_key

    cut = next((m.start() for m in re.finditer(":", text) if _OVERRIDE.match(text[m.start() + 1:])), None)
    path, overrides = (text, "") if cut is None else (text[:cut], text[cut + 1:])
    if not path.strip() or (cut is None and ":" in text and not Path(text).exists()):
        raise InputError(where, f"must be PATH or PATH:table.key=VALUE such as a.csv:load.pressure=40kPa, "
                         f"got {text!r}")
    case = {}
    for item in filter(None, (t.strip() for t in overrides.split(","))):
        match = _OVERRIDE.match(item)
        if match is None:
            raise InputError(where, f"{item!r} in {text!r} is not table.key=VALUE such as load.pressure=40kPa")
        key = check_key(match["key"], f"{where} {text!r}")
        table, dimension, unit, _ = KEYS[key]
        if match["table"] not in (None, table):
            raise InputError(where, f"{match['table']}.{key} in {text!r} is not a case key; write {table}.{key}")
        name, value = f"{where} {table}.{key}", item[match.end():].strip()
        if key in case:
            raise InputError(where, f"{text!r} sets {table}.{key} twice; give each key once")
        if dimension is not None:
            case[key] = to_core(value, dimension, name)
        else:
            try:
                case[key] = int(value) if key == "layers" else float(value)
            except ValueError:
                raise InputError(name, f"must be {'an integer' if key == 'layers' else 'a number'}, got "
                                 f"{value!r}") from None
    return Curve(Path(path), case)


def split_header(header: str) -> tuple[str, str]:
    """'force [kN]' -> ('force', 'kN'); 'deflection_mm' -> ('deflection', 'mm'); 'load' -> ('load', '')."""
    match = _HEADER.match(header)
    name, unit = header.strip(), ""
    if match:
        name = match["name"].strip()
        unit = (match["a"] or match["b"] or match["c"] or "").strip()
    low = name.lower()
    if not unit and "_" in low:
        head, _, tail = low.rpartition("_")
        if head in FORCE_NAMES + DEFLECTION_NAMES:
            return head, name[len(head) + 1:]
    return low, unit


def read_csv(path: str | Path, columns: dict | None = None) -> Measured:
    """Read a measured curve file; see the module docstring. Bad data raise a one-line InputError naming
    the row (the file's line number) and the column."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("data file", f"{str(path)!r} does not exist; give the path of a CSV file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("data file", f"{str(path)!r} cannot be read as UTF-8 text ({type(exc).__name__})") from None
    rows = list(csv.reader(text.splitlines()))
    return from_rows(rows, source=str(path), columns=columns)


def from_rows(rows: list[list[str]], source: str = "<data>", columns: dict | None = None) -> Measured:
    """Measured curves from CSV rows (the first row is the header)."""
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise InputError(source, "is empty; it needs a header row such as 'force [N],deflection [mm]' and data rows")
    header = [h.strip() for h in rows[0]]
    chosen = _choose_columns(header, columns or {}, source)
    factors, units = {}, {}
    for role, dimension in (("force", "force"), ("deflection", "length")):
        _, unit = split_header(header[chosen[role]])
        units[role] = unit
        factors[role] = 1.0 if not unit else to_core(f"1 {unit}", dimension,
                                                        f"{source} column {header[chosen[role]]!r}")
    values = {"force": [], "deflection": []}
    tests, lines = [], []
    for line, row in enumerate(rows[1:], start=2):
        for role in ("force", "deflection"):
            col = chosen[role]
            cell = row[col].strip() if col < len(row) else ""
            where = f"{source} row {line}, column {header[col]!r}"
            if not cell:
                raise InputError(where, "is missing a value; every data row needs a force and a deflection")
            try:
                number = float(cell)
            except ValueError:
                raise InputError(where, f"is not a number: {cell!r}") from None
            if not math.isfinite(number):
                raise InputError(where, f"is not a finite number: {cell!r}")
            values[role].append(number * factors[role])
        tests.append(row[chosen["test"]].strip() if "test" in chosen and chosen["test"] < len(row) else "")
        lines.append(line)
    if not lines:
        raise InputError(source, "has a header but no data rows")
    force, deflection, lines = np.array(values["force"]), np.array(values["deflection"]), np.array(lines)
    names = list(dict.fromkeys(tests))
    out, notes = [], []
    for name in names:
        pick = np.array([t == name for t in tests])
        test, note = _oriented(Test(name, force[pick], deflection[pick], lines[pick]), source, header, chosen)
        out.append(test)
        notes.extend(note)
    return Measured(tuple(out), source, {k: header[v] for k, v in chosen.items()}, units, tuple(notes))


def _choose_columns(header: list[str], given: dict, source: str) -> dict[str, int]:
    """Column index of each role: given by name, else recognised by name."""
    chosen: dict[str, int] = {}
    for role, wanted in given.items():
        if role not in ("force", "deflection", "test"):
            raise InputError("--columns", f"names roles force, deflection and test, got {role!r}")
        if wanted not in header:
            raise InputError("--columns", f"{role}={wanted!r} is not a column of {source} (columns: "
                             f"{', '.join(map(repr, header))})")
        chosen[role] = header.index(wanted)
    for role, names in (("force", FORCE_NAMES), ("deflection", DEFLECTION_NAMES), ("test", TEST_NAMES)):
        if role in chosen:
            continue
        hits = [i for i, h in enumerate(header) if split_header(h)[0] in names]
        if len(hits) > 1 and role != "test":
            hits = [i for i in hits if _is_unit(split_header(header[i])[1], role)] or hits
        if len(hits) > 1:
            raise InputError(source, f"has several {role} columns ({', '.join(repr(header[i]) for i in hits)}); "
                             f"choose one with --columns {role}=NAME")
        if hits:
            chosen[role] = hits[0]
        elif role != "test":
            raise InputError(source, f"has no {role} column: none of the columns {', '.join(map(repr, header))} is "
                             f"named {' or '.join(names)} (with a unit such as '{names[0]} [N]'); name it with "
                             f"--columns {role}=NAME")
    return chosen


def _is_unit(unit: str, role: str) -> bool:
    """Whether `unit` (possibly empty) is a unit of a force (`role` 'force') or a length."""
    if not unit:
        return True
    try:
        to_core(f"1 {unit}", "force" if role == "force" else "length", role)
    except InputError:
        return False
    return True


def _oriented(test: Test, source: str, header, chosen) -> tuple[Test, list[str]]:
    """The test with force and deflection positive along the load (see the module docstring)."""
    label = f"test {test.name!r}" if test.name else "the data"
    where = f"{source} ({label})"
    if not np.any(test.force != 0):
        raise InputError(f"{where} column {header[chosen['force']]!r}", "never leaves zero; the curve needs loads")
    if not np.any(test.deflection != 0):
        raise InputError(f"{where} column {header[chosen['deflection']]!r}",
                         "never leaves zero; the curve needs deflections")
    notes = []
    peak = int(np.argmax(np.abs(test.force)))
    force, deflection = test.force, test.deflection
    if force[peak] < 0:
        force = -force
        notes.append(f"{label}: force negated (negative at its largest magnitude); loads are taken positive "
                     "along the case's tip force")
    if deflection[peak] < 0:
        deflection = -deflection
        notes.append(f"{label}: deflection negated (it pointed against the force); deflections are taken "
                     "positive along the load")
    return Test(test.name, force, deflection, test.rows), notes


def from_arrays(force, deflection, test=None, source: str = "<arrays>") -> Measured:
    """Measured curves from arrays of force (N) and deflection (mm) in recorded order (and test labels)."""
    force, deflection = np.asarray(force, dtype=float).ravel(), np.asarray(deflection, dtype=float).ravel()
    if force.shape != deflection.shape:
        raise InputError(source, f"force and deflection must have the same length, got {force.size} and "
                         f"{deflection.size}")
    labels = [""] * force.size if test is None else [str(t) for t in test]
    rows = [["force", "deflection", "test"]] + [[repr(float(f)), repr(float(d)), t] for f, d, t in
                                                zip(force, deflection, labels, strict=True)]
    return from_rows(rows, source)
