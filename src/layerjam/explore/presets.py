"""Cases the page starts from: the repository's examples (where they are on disk: a source checkout or an
editable install) and a finger of a soft gripper; and the case-file mapping of a case file, a Case or a Problem."""

from __future__ import annotations

import tomllib
from pathlib import Path

from ..errors import InputError

#: examples/ of the source tree beside src/
EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
EXAMPLE_FILES = ("fea_n10", "experiment", "three_point_caruso")
#: a gripper finger: 15 PET sheets of 0.2 mm, 80 × 15 mm, μ = 0.35, 70 kPa, 1.5 N at the tip
FINGER = {
    "beam": {"length": "80 mm", "width": "15 mm", "height": "3 mm", "layers": 15, "youngs_modulus": "4 GPa",
             "friction": 0.35},
    "support": {"type": "cantilever"},
    "load": {"pressure": "70 kPa", "tip_force": ["0 N", "-1.5 N"]},
    "solver": {"model": "auto"},
    "output": {"stations": ["10 mm", "40 mm"], "load_factors": [0.5, 1.0]},
}
DEFAULT = "finger"


def presets() -> dict[str, dict]:
    """{name: case-file mapping} of the presets: the finger and the examples found on disk."""
    found = {"finger": FINGER}
    for name in EXAMPLE_FILES:
        path = EXAMPLES / f"{name}.toml"
        if path.is_file():
            found[name] = tomllib.loads(path.read_text(encoding="utf-8-sig"))
    return found


def parse_text(text: str) -> dict:
    """The mapping of a case file's text; InputError ("case file …") if it is not TOML."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("case file", f"is not valid TOML: {exc}") from None


def mapping_for(start=None) -> dict:
    """The mapping the page starts from: `start` is None (the finger), a preset name, a case-file path, a mapping,
    a `layerjam.config.Case` or a `layerjam.Problem` (its case file as `layerjam fit` writes it, model "auto")."""
    from ..config import Case
    from ..problem import Problem

    if start is None:
        return presets()[DEFAULT]
    if isinstance(start, dict):
        return start
    if isinstance(start, str) and start in presets():
        return presets()[start]
    if isinstance(start, str | Path):
        path = Path(start)
        try:
            return parse_text(path.read_text(encoding="utf-8-sig"))
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError("case file", f"{str(path)!r} cannot be read ({type(exc).__name__})") from None
    if isinstance(start, Case):
        if start.source and Path(start.source).is_file():
            return mapping_for(start.source)
        return _written(start.problem, start.model.name, start.options)
    if isinstance(start, Problem):
        from ..cljm import CljmOptions

        mapping = _written(start, "cljm", CljmOptions())
        mapping["solver"] = {"model": "auto"}
        return mapping
    raise InputError("explore", f"starts from a case file, a Case, a Problem or a mapping, got {type(start).__name__}")


def _written(problem, model: str, options) -> dict:
    """The mapping of the case file `layerjam fit` writes for `problem` (and beam.strength)."""
    from ..design.fitting import case_text

    mapping = tomllib.loads(case_text(problem, model, options))
    if problem.beam.strength is not None:
        mapping["beam"]["strength"] = f"{problem.beam.strength!r} MPa"
    return mapping
