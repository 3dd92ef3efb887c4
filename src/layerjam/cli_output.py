"""What the `layerjam` command prints and the options its commands share: the run report (model, plan, slip
loads, the verdict and every note), the measured curve's RMS difference, the progress bar around a solve, the
figure formats and the --models list."""

from __future__ import annotations

from pathlib import Path

import click

from .errors import InputError


def solve_with_progress(plan, label=None):
    """Solve `plan` with a progress bar (layerjam.planner.solve_plan)."""
    from .planner import solve_plan
    from .progress import Progress

    progress = Progress(label or plan.label, plan.problem)
    try:
        return solve_plan(plan, progress)
    finally:
        progress.close()


def figure_options(function):
    """--format and --dpi of the figures."""
    function = click.option("--dpi", type=click.IntRange(30, 1200), default=200, show_default=True,
                            help="resolution of PNG figures")(function)
    return click.option("--format", "formats", default="png", show_default=True,
                        help="figure formats, comma-separated: png, svg, pdf")(function)


def parse_formats(text: str) -> tuple[str, ...]:
    """The figure formats of --format ("png,svg"): an InputError naming the flag for an unknown one."""
    from .plot import FORMATS

    formats = tuple(dict.fromkeys(t.strip().lower() for t in text.split(",")))
    if not formats or any(f not in FORMATS for f in formats):
        raise InputError("--format", f"must list formats among {', '.join(FORMATS)} such as png,pdf, got {text!r}")
    return formats


def measured_overlay(path: Path | None, results) -> tuple | None:
    """The measured curve of --data, with the RMS difference of each result printed."""
    if path is None:
        return None
    from .compare import read_measured, rms_difference

    deflection, load = read_measured(path)
    for r in results:
        click.echo(f"{r.label or r.model}: RMS difference to {path.name} {rms_difference(r, deflection, load):.4g} mm "
                   f"({len(load)} measured points; deflection at the measured loads)")
    return [(f"measured ({path.name})", deflection, load)]


def verdict_text(result) -> str:
    """'trusted' or 'not trusted' with the plan's reason."""
    return ("trusted" if result.trusted else "NOT trusted") + f" ({result.info['plan']['reason']})"


def split_models(specs: str) -> list[str]:
    """The entries of --models ("auto,cljm:continuum,layers"), each checked before anything is solved."""
    from . import models

    tokens = [t.strip() for t in specs.split(",")]
    if not tokens or any(not t for t in tokens):
        raise InputError("--models", f"must list models such as auto,cljm,layers,cljm:continuum, got {specs!r}")
    for token in tokens:
        if token != "auto":
            models.variant_keys(token)  # an unknown model or variant is an error before anything is solved
    return tokens


def print_report(result, out: Path) -> None:
    from .compare import advice
    from .levels import applied_load

    name, magnitude, unit = applied_load(result.problem)
    plan = result.info["plan"]
    click.echo(f"model {result.model} ({result.label}), geometry {plan['geometry']}, contact law "
               f"{plan['contact_pressure']}: {plan['reason']}")
    click.echo(f"first slip {load_text(result.first_slip)}, full slip {load_text(result.full_slip)}; section law "
               f"(Eq. 5-6): Q_slip = {result.q_slip:.4g} N, Q_max = {result.q_max:.4g} N")
    click.echo(f"final load factor {result.load_factor[-1]:.4g}: {name} {result.load_factor[-1] * magnitude:.4g} "
               f"{unit}, deflection at the load point {result.deflection[-1]:.5g} mm, tip displacement "
               f"({result.tip_dx[-1]:.5g}, {result.tip_dy[-1]:.5g}) mm; {result.steps} solved steps (the "
               f"unloaded state included), {result.info.get('run_time_s', float('nan')):.3g} s")
    click.echo(f"regime reached: {result.regime or 'not recorded by this model'}; "
               f"{'trusted' if result.trusted else 'NOT trusted'} by docs/VALIDATION.md")
    hint = advice(result)
    for note in result.problem.caveats + result.flags + ([hint] if hint else []):
        click.echo(f"note: {note}")
    click.echo(f"results in {out}")


def load_text(value: float) -> str:
    """A slip load for the terminal: '3.333 N', 'never (no shear force)' or 'not reached'."""
    if value == float("inf"):
        return "never (no load makes a shear force)"
    return f"{value:.4g} N" if value == value else "not reached"
