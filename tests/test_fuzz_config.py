"""Fuzz of the case-file loader: generated mappings and TOML texts never raise anything but an InputError
with a one-line message (the loader only; nothing is solved)."""

import copy
import dataclasses
import math
import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from layerjam import models
from layerjam.config import BEAM_KEYS, LOAD_KEYS, OUTPUT_KEYS, Case, case_from_mapping, parse_case
from layerjam.errors import InputError

BASE = {
    "beam": {"length": "40 mm", "width": "20 mm", "height": "5 mm", "layers": 10, "youngs_modulus": "300 MPa",
             "friction": 0.5},
    "load": {"pressure": "0.1 MPa", "tip_force": ["0 N", "-3 N"], "path": [0, 1]},
    "solver": {"model": "cljm", "geometry": "small"},
    "output": {"stations": ["1 mm", "10 mm"], "load_factors": [0.5, 1.0], "figures": False},
}


def _solver_keys() -> list[str]:
    keys = ["model"]
    for name in models.names():
        try:
            keys += [f.name for f in dataclasses.fields(models.get(name).options_type)]
        except InputError:  # a model that is not installed
            continue
    return keys


KEYS = {"beam": list(BEAM_KEYS), "load": list(LOAD_KEYS), "solver": _solver_keys(), "output": list(OUTPUT_KEYS)}
UNITS = ["mm", "m", "in", "kg", "N", "kN", "MPa", "kPa", "GPa", "Pa", "deg", "rad", "N/mm", "N*mm", "N mm",
         "N/mm**3", "%", "s", "", "foo", "mm**2", "degC", "1/mm", "**", "mm mm"]

numbers = (st.integers() | st.integers(min_value=-(10**400), max_value=10**400)
           | st.floats(allow_nan=True, allow_infinity=True))
quantities = st.builds(lambda n, u: f"{n} {u}", numbers, st.sampled_from(UNITS))
texts = st.text(max_size=12) | st.sampled_from(["small", "large", "paper", "blocks", "cljm", "layers", "calculix",
                                                "10**10**10 mm", "inf", "nan mm", "1e400 mm", "-0 mm", "5"])
scalars = st.none() | st.booleans() | numbers | quantities | texts
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4)
                      | st.dictionaries(st.text(max_size=6) | st.sampled_from(["s", "angle"]), inner, max_size=3),
                      max_leaves=8)
keys = st.sampled_from(["beam", "load", "solver", "output"]).flatmap(
    lambda table: st.tuples(st.just(table), st.sampled_from(KEYS[table]) | st.text(max_size=8)))
mutations = st.lists(st.tuples(keys, st.booleans(), values), max_size=4)
tables = st.sampled_from(["beam", "load", "solver", "output", "bean", ""])


def mutate(edits, drop_table=None) -> dict:
    data = copy.deepcopy(BASE)
    for (table, key), delete, value in edits:
        if delete:
            data[table].pop(key, None)
        else:
            data[table][key] = value
    if drop_table is not None:
        data.pop(drop_table, None)
    return data


SCALARS = [None, True, False, 0, 1, -1, 2, 10**19, -(10**400), 0.0, -0.0, 1e-300, 1e308, math.nan, math.inf,
           -math.inf, "", " ", "5", "mm", "1e400 mm", "10**10**10 mm", "nan mm", "small", "large", "paper", "cljm",
           "layers", "calculix", "0x10 mm", "1__0 mm", "5 mm mm", "\n", "\x00", "é"]


def random_value(rng: random.Random, depth: int = 0):
    """A value of any type a case file (or a careless caller) could hold."""
    kind = rng.randrange(9 if depth < 2 else 6)
    if kind == 0:
        return rng.choice(SCALARS)
    if kind == 1:
        return rng.choice([rng.randint(-5, 300), rng.randint(-(2**70), 2**70)])
    if kind == 2:
        return rng.choice([rng.uniform(-10, 100), float(f"{rng.choice('+-')}1e{rng.randint(-330, 330)}")])
    if kind in (3, 4):
        number = rng.choice([rng.randint(-3, 100), rng.uniform(-5, 100), "1e5", "-0", ".5", "inf"])
        return f"{number}{rng.choice(['', ' '])}{rng.choice(UNITS)}"
    if kind == 5:
        return "".join(rng.choice("0123456789 .e+-*/^()_mNkgPaGMdeg%°µ\"'\n[]{}=#") for _ in range(rng.randint(0, 12)))
    if kind == 6 or kind == 7:
        return [random_value(rng, depth + 1) for _ in range(rng.randint(0, 3))]
    return {rng.choice(["s", "angle", "x", ""]): random_value(rng, depth + 1) for _ in range(rng.randint(0, 3))}


def random_case(seed: int) -> dict:
    """The base case with a few random keys set to random values or removed (and maybe a table dropped)."""
    rng = random.Random(seed)
    edits = []
    for _ in range(rng.randint(1, 4)):
        table = rng.choice(list(KEYS))
        key = rng.choice(KEYS[table]) if rng.random() < 0.85 else rng.choice(["lenght", "", "x y", "[a]", "\n"])
        edits.append(((table, key), rng.random() < 0.15, random_value(rng)))
    drop = rng.choice([None] * 12 + ["beam", "load", "solver", "output"])
    data = mutate(edits, drop)
    if rng.random() < 0.05:
        data[rng.choice(["bean", "Solver", "output2"])] = {}
    if rng.random() < 0.05:
        data[rng.choice(list(data) or ["beam"])] = random_value(rng)
    return data


def loads_or_input_error(load, arg) -> None:
    """`load(arg)` returns a Case or raises an InputError with a one-line message; anything else fails."""
    try:
        case = load(arg)
    except InputError as exc:
        message = str(exc)
        assert message and "\n" not in message and len(message) < 600, message
        return
    assert isinstance(case, Case)


@settings(max_examples=10_000, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(st.integers(min_value=0, max_value=2**64))
def test_random_mappings_give_a_case_or_an_input_error(seed):
    """10 000 cases from seeded generators (fast); a failure names the seed: random_case(seed) rebuilds it."""
    loads_or_input_error(case_from_mapping, random_case(seed))


@settings(max_examples=200, deadline=None, suppress_health_check=list(HealthCheck))
@given(mutations, st.none() | tables)
def test_mappings_give_a_case_or_an_input_error(edits, drop_table):
    """The same with hypothesis' own structured values, which shrink to a minimal failing mapping."""
    loads_or_input_error(case_from_mapping, mutate(edits, drop_table))


def toml_value(value) -> str:
    """`value` written as a TOML value (None, which TOML has not, as an empty inline table)."""
    if value is None or isinstance(value, dict):
        return "{" + ", ".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in (value or {}).items()) + "}"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return '"' + "".join(c if c.isprintable() and c not in '"\\' else f"\\u{ord(c):04x}" for c in value) + '"'


def toml_key(key: str) -> str:
    return toml_value(str(key))


def to_toml(data: dict) -> str:
    """A TOML text of `data`: top-level values first, then one [table] per dict."""
    top = "".join(f"{toml_key(k)} = {toml_value(v)}\n" for k, v in data.items() if not isinstance(v, dict))
    return top + "\n".join(f"[{toml_key(name)}]\n" + "".join(f"{toml_key(k)} = {toml_value(v)}\n"
                                                             for k, v in table.items())
                            for name, table in data.items() if isinstance(table, dict))


@settings(max_examples=1_000, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(st.integers(min_value=0, max_value=2**64), st.text(max_size=30), st.integers(min_value=0, max_value=400))
def test_toml_texts_give_a_case_or_an_input_error(seed, garbage, where):
    text = to_toml(random_case(seed))
    loads_or_input_error(parse_case, text)
    loads_or_input_error(parse_case, text[:where] + garbage + text[where:])


def test_the_base_case_is_valid():
    assert isinstance(case_from_mapping(copy.deepcopy(BASE)), Case)
    assert isinstance(parse_case(to_toml(BASE)), Case)
