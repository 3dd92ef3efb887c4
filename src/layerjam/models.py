"""The registry of models: each takes a Problem and its options and returns a Result.

A model module registers a `Model` with the name used in case files (`[solver] model = "..."`) and in
`layerjam compare --models`. Variants are written `name:value` (a value of one of the model's choice
options, e.g. `cljm:blocks`) or `name:key=value`, several joined by `+` (`cljm:blocks+geometry=small`).
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .capabilities import Capabilities
from .errors import InputError, shown
from .options import parse_options, suggest

#: model name -> module that defines `MODEL`
_MODULES = {"cljm": "layerjam.cljm", "layers": "layerjam.layers", "calculix": "layerjam.fea",
            "classic": "layerjam.classic", "sequential": "layerjam.sequential"}


@dataclass(frozen=True)
class Model:
    """A solver: `solve(problem, options, progress=None) -> Result`; `options_type` is its options dataclass;
    `capabilities`, what it solves and where the validation report trusts it (layerjam.capabilities).

    `progress`, if given, is called as progress(load_factor, message) while the model solves.
    """

    name: str
    options_type: type
    solve: Callable[..., Any]
    summary: str
    capabilities: Capabilities = Capabilities()


def names() -> list[str]:
    return list(_MODULES)


def get(name: str) -> Model:
    """The registered model `name`; an InputError if it is unknown or its module cannot be imported."""
    if not isinstance(name, str) or name not in _MODULES:
        raise InputError("solver.model", f"must be one of {', '.join(map(repr, _MODULES))}, got {shown(name)}"
                         f"{suggest(name, _MODULES)}")
    try:
        return importlib.import_module(_MODULES[name]).MODEL
    except ImportError as exc:
        raise InputError("solver.model", f"'{name}' is not available in this installation ({exc})") from None


def solved_again(result, load_factor: float):
    """A model's own result (no `Result.resolver`) solved again by the model whose options it recorded, landing
    on `load_factor` too (`Result.resolved_at`); ValueError where the result does not say how it was solved."""
    from .levels import with_levels

    options = result.info.get("options")
    for name in names() if isinstance(options, dict) else ():
        try:
            model = get(name)
        except InputError:
            continue
        if {f.name for f in dataclasses.fields(model.options_type)} == set(options):
            solved = model.solve(with_levels(result.problem, (load_factor,)), model.options_type(**options))
            solved.problem = result.problem
            return solved
    raise ValueError(f"{result.model}: no solved step at load factor {load_factor:g}, and the result does not say "
                     "how it was solved (solve with layerjam.solve to re-solve on demand)")


def declared(name: str) -> Capabilities:
    """The declared capabilities and trust of model `name`."""
    return get(name).capabilities


def owner_of(key: str) -> str | None:
    """The model whose options include `key`, if any (for errors that name the model a key belongs to)."""
    for name in _MODULES:
        try:
            model = get(name)
        except InputError:
            continue
        if key in [f.name for f in dataclasses.fields(model.options_type)]:
            return name
    return None


def parse_variant(spec: str, base: dict[str, Any] | None = None) -> tuple[Model, Any, str]:
    """'cljm', 'cljm:blocks' or 'layers:elements=200+geometry=small' -> (model, options, label); `base` gives
    values (such as geometry) that the variant starts from where the model has that option."""
    model, values = variant_keys(spec, base)
    return model, parse_options(model.options_type, values, section=f"--models {model.name}"), spec.strip()


def variant_keys(spec: str, base: dict[str, Any] | None = None) -> tuple[Model, dict[str, Any]]:
    """'cljm:blocks+geometry=small' -> (the model, {option: value} of what the variant sets, over the options of
    `base` that the model has)."""
    name, _, rest = spec.strip().partition(":")
    model = get(name)
    own = {f.name for f in dataclasses.fields(model.options_type)}
    values: dict[str, Any] = {k: v for k, v in (base or {}).items() if k in own}
    for token in filter(None, (t.strip() for t in rest.split("+"))):
        if "=" in token:
            key, _, raw = token.partition("=")
            values[key.strip()] = _literal(raw.strip())
            continue
        owners = [f.name for f in dataclasses.fields(model.options_type)
                  if f.metadata.get("choices") and token in f.metadata["choices"]]
        if len(owners) != 1:
            raise InputError("--models", f"variant '{token}' of model '{name}' is not a value of exactly one of "
                             f"its options; write it as key=value")
        values[owners[0]] = token
    return model, values


def _literal(raw: str) -> Any:
    for convert in (int, float):
        try:
            return convert(raw)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(raw.lower(), raw)
