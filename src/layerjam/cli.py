"""The `layerjam` command: run a case file, compare models, run the paper's demo, list options.

Every failure ends with one line on stderr: bad input (also bad command-line usage), exit code 2; a solver
that cannot go on, exit code 3; a file that cannot be read or written (no permission, disk full), exit code 1;
Ctrl-C, exit code 130, and SIGTERM, 143. Results are written atomically: a failed or interrupted run leaves
earlier results untouched, except that a solver that stops part-way (exit code 3) writes the curve up to where
it stopped, marked partial.
"""

from __future__ import annotations

import signal
import sys
import threading
from pathlib import Path

import click

from .cli_output import (
    figure_options,
    measured_overlay,
    parse_formats,
    print_report,
    solve_with_progress,
    split_models,
    verdict_text,
)
from .errors import InputError, LayerjamError, SolverError

EXIT_OUTPUT, EXIT_INPUT, EXIT_SOLVER, EXIT_INTERRUPTED, EXIT_TERMINATED = 1, 2, 3, 130, 143
INTERRUPTED = "layerjam: interrupted; no results were written (earlier results are untouched)"


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that a run stops as cleanly as on Ctrl-C."""


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="layerjam")
def cli():
    """Layer jamming beams: the continuum layer jamming model and its layer-wise and FE references."""


@cli.command()
@click.argument("case", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="folder for curve.csv, profiles.csv, fields.csv, summary.json and figures")
@click.option("--no-figures", is_flag=True, help="skip the figures")
@click.option("--data", "data", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="a measured curve (CSV with deflection_mm and load_N columns) to overlay, with the RMS difference")
@figure_options
def run(case: Path, out: Path, no_figures: bool, data: Path | None, formats: str, dpi: int):
    """Solve the case file CASE and write its results into the folder OUT."""
    from .app import write_run
    from .config import load_case
    from .export import save
    from .files import check_target

    parsed = load_case(case)
    check_target(out)
    kinds = parse_formats(formats)
    figures = parsed.output.figures and not no_figures
    try:
        result = solve_with_progress(parsed.plan)
    except SolverError as exc:
        if exc.partial is None:
            raise
        exc.partial.flags.append(f"partial: {exc}")
        save(exc.partial, out, figures=False)
        click.echo(f"partial results (up to load factor {exc.load_factor:.4g}, marked partial) in {out}")
        raise
    write_run(result, out, parsed, figures=figures, measured=measured_overlay(data, [result]), formats=kinds, dpi=dpi)
    print_report(result, out)


@cli.command()
@click.argument("case", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--models", "specs", default=None,
              help="comma-separated models; a variant is model:value or model:key=value, several joined by + "
                   "(e.g. cljm:continuum, cljm:formulation=paper+blocks, layers:elements=400); default: "
                   "cljm (finite-n), cljm:continuum, the paper's CLJM and layers, those that can solve the case")
@click.option("--reference", "reference", default=None,
              help="the model (a --models entry) against which differences are taken; default: the best "
                   "validated one that solved the case")
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="folder for the side-by-side results and figures")
@click.option("--no-figures", is_flag=True, help="skip the figures")
@click.option("--data", "data", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="a measured curve (CSV with deflection_mm and load_N columns) to overlay, with the RMS difference")
@figure_options
def compare(case: Path, specs: str | None, reference: str | None, out: Path, no_figures: bool, data: Path | None,
            formats: str, dpi: int):
    """Solve CASE with several models and compare their curves and profiles."""
    from .app import compare_case
    from .compare import DEFAULT_MODELS, deflection_table, format_table, reference_of
    from .config import load_case
    from .export import write_result
    from .files import atomic_directory, check_target, slug
    from .levels import default_levels

    parsed = load_case(case)
    kinds = parse_formats(formats)
    tokens = split_models(specs or DEFAULT_MODELS)
    check_target(out)
    levels = parsed.problem.profile_load_factors or tuple(default_levels(parsed.problem))  # solved steps
    from .progress import Progress

    results, skipped = compare_case(parsed, tokens, strict=specs is not None,
                                    progress=lambda plan: Progress(plan.label, plan.problem))
    base = reference_of(results, reference)
    rows = deflection_table(results, levels, base)
    table = format_table(results, rows, base)
    measured = measured_overlay(data, results)
    with atomic_directory(out) as work:
        for r in results:
            write_result(r, work, figures=False, prefix=f"{slug(r.label)}_")
        (work / "comparison.txt").write_text(table + "\n" + "".join(f"note: {n}\n" for n in skipped),
                                             encoding="utf-8")
        if parsed.output.figures and not no_figures:
            from .compare import refined
            from .plot import comparison_figures

            comparison_figures(results, work, reference=measured, formats=kinds, dpi=dpi,
                               load_factors=parsed.problem.profile_load_factors or None,
                               curves=[refined(r) for r in results])
    click.echo(table)
    for note in skipped + parsed.problem.caveats:
        click.echo(f"note: {note}")
    for r in results:
        click.echo(f"{r.label}: {r.info.get('run_time_s', float('nan')):.3g} s, {verdict_text(r)}" +
                   "".join(f"\n  note: {f}" for f in r.flags))
    click.echo(f"results in {out}")


@cli.command()
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), default=Path("layerjam-demo"),
              show_default=True, help="folder for the demo's figures and tables")
@figure_options
def demo(out: Path, formats: str, dpi: int):
    """Run the paper's two cases (the FEA case with n = 10 and 25, the experiment) and Caruso et al.'s
    three-point strip, and draw them."""
    from .demo import run_demo
    from .files import check_target

    check_target(out)
    click.echo(run_demo(out, parse_formats(formats), dpi))


@cli.command()
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), default=Path("docs"),
              show_default=True, help="folder for VALIDATION.md and images/validation/")
@click.option("--quick", is_flag=True, help="n = 10 only and a coarse FE mesh (what CI runs)")
def validate(out: Path, quick: bool):
    """Regenerate the validation report: every model side by side on the paper's cases."""
    from .validate import run_validation

    path = run_validation(out, quick=quick, log=lambda m: click.echo(m, err=True))
    click.echo(f"report in {path}")


@cli.command()
@click.argument("model", required=False)
def options(model: str | None):
    """List the options of MODEL (or of every model), with their defaults."""
    from . import models
    from .options import describe

    for name in [model] if model else models.names():
        spec = models.get(name)
        click.echo(f"[solver] model = \"{name}\"  ({spec.summary})")
        for key, default, doc in describe(spec.options_type):
            click.echo(f"  {key} = {default!r}\n      {doc}")


@cli.command()
@click.argument("case", type=click.Path(dir_okay=False, path_type=Path))
@click.argument("measured", type=click.Path(dir_okay=False, path_type=Path), required=False)
@click.option("--data", "specs", multiple=True,
              help="a measured curve and the case keys that differ for it, PATH:table.key=VALUE[,...] (e.g. "
                   "a.csv:load.pressure=40kPa); repeated, the curves are fitted at once with shared parameters")
@click.option("--params", "params", default="youngs_modulus,friction", show_default=True,
              help="comma-separated case keys to fit (youngs_modulus, friction, pressure, height, ...)")
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="folder for fit.json, fitted.toml, fit.png (fit_CURVE.png per curve of a joint fit) and "
                   "residuals.png")
@click.option("--bounds", "bounds", multiple=True, help="key=low:high, e.g. friction=0.1:1.5 (units allowed)")
@click.option("--columns", "columns", default=None,
              help="name the CSV columns: force=NAME,deflection=NAME[,test=NAME]")
@click.option("--model", "model", default=None,
              help="model or variant (default: the case's, planned as `run` plans it; auto if none)")
@click.option("--loss", "loss", default="linear", show_default=True,
              help="least_squares loss: linear, soft_l1, huber, cauchy, arctan")
@click.option("--noise", "noise", default=None,
              help="the measurement noise of the deflections for the verdict, e.g. 0.05mm (default: from the data)")
@click.option("--no-figures", is_flag=True, help="skip fit.png and residuals.png")
def fit(case: Path, measured: Path | None, specs, params: str, out: Path, bounds, columns, model, loss, noise,
        no_figures):
    """Fit case keys of CASE to the measured load-deflection curve(s) in MEASURED (CSV), or to several curves
    (--data repeated, each with its own case keys) at once: one fit.json, a figure per curve."""
    import tomllib

    from .app import own_keys
    from .config import load_case
    from .design.data import Curve, curve_spec
    from .design.fitting import fit as run_fit
    from .design.fitting import parse_bounds
    from .files import check_target

    curves = ([Curve(measured)] if measured is not None else []) + [curve_spec(s) for s in specs]
    if not curves:
        raise InputError("fit", "needs measured data: MEASURED (a CSV file) or --data PATH[:table.key=VALUE,...]")
    parsed = load_case(case)
    check_target(out)
    named = {}
    for item in filter(None, (t.strip() for t in (columns or "").split(","))):
        role, eq, name = item.partition("=")
        if not eq:
            raise InputError("--columns", f"must be role=NAME such as force=Load [kN], got {item!r}")
        named[role.strip()] = name.strip()
    spec = model or parsed.plan.requested
    from .units import to_core

    result = run_fit(parsed.problem, curves, params=params, model=spec, options=own_keys(parsed.solver, spec),
                     bounds=parse_bounds(bounds), loss=loss, columns=named,
                     noise=None if noise is None else to_core(noise, "length", "--noise"))
    base = tomllib.loads(case.read_text(encoding="utf-8-sig"))
    result.save(out, base_case=base, figures=not no_figures)
    click.echo(f"model {result.model}")
    if len(result.sets) > 1:
        click.echo(f"{len(result.sets)} curves fitted at once: " + "; ".join(s.name for s in result.sets))
    for name, p in result.parameters.items():
        unit = f" {p['unit']}" if p["unit"] else ""
        if p["identifiable"]:
            lo, hi = p["ci95"]
            click.echo(f"  {name} = {p['value']:.6g}{unit} ± {p['stderr']:.3g} (95 %: {lo:.6g} … {hi:.6g}), "
                       f"start {p['start']:.6g}")
        else:
            click.echo(f"  {name} = {p['value']:.6g}{unit}: not identifiable ({p['note']})")
    click.echo(f"RMS residual {result.rms:.4g} mm, max {result.max_residual:.4g} mm, {result.residuals.size} points, "
               f"{result.evaluations} evaluations, {result.time_s:.3g} s")
    click.echo(f"adequate: {result.reason}" if result.adequate else
               f"warning: the fit is not adequate: {result.reason}")
    for note in list(result.measured.notes) + result.notes[1:]:
        click.echo(f"note: {note}")
    click.echo(f"results in {out}")


@cli.command()
@click.argument("case", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--vary", "vary", multiple=True, required=True,
              help="key=low:high:count, key=log:low:high:count or key=v1,v2,...; several make a grid")
@click.option("--samples", type=int, default=None, help="draw this many Latin hypercube designs instead of the grid")
@click.option("--seed", type=int, default=0, show_default=True, help="seed of the Latin hypercube")
@click.option("--require", "require", multiple=True, help="a target such as \"stiffness_range>=50\" (best.csv)")
@click.option("--model", "model", default=None,
              help="model or variant (default: the case's, planned per design as `run` plans it; auto if none)")
@click.option("--at-deflection", "at_deflection", default=None, help="also report the load at this deflection")
@click.option("--density", "density", default="1380 kg/m^3", show_default=True,
              help="sheet density for the mass per unit area (default: rigid PVC)")
@click.option("--workers", type=int, default=None, help="local processes (default: the CPU count; 1 = serial)")
@click.option("--scheduler", default=None, help="tcp://HOST:PORT of a Dask scheduler, or 'local' for a LocalCluster")
@click.option("--resume", is_flag=True, help="continue an interrupted sweep into the same OUT")
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="folder for designs.csv (+ .parquet), best.csv and charts")
@click.option("--no-figures", is_flag=True, help="skip the charts")
def sweep(case: Path, vary, samples, seed, require, model, at_deflection, density, workers, scheduler, resume, out,
          no_figures):
    """Solve a grid (or a Latin hypercube) of designs around CASE and tabulate the designer's metrics."""
    from .app import own_keys
    from .config import load_case
    from .design.sweeping import parse_vary
    from .design.sweeping import sweep as run_sweep
    from .units import to_core

    parsed = load_case(case)
    axes = {a.key: a for a in (parse_vary(v) for v in vary)}
    if len(axes) != len(vary):
        raise InputError("--vary", "varies a key twice; give each key once")
    spec = model or parsed.plan.requested
    table = run_sweep(parsed.problem, axes, model=spec, options=own_keys(parsed.solver, spec), samples=samples,
                      seed=seed, require=require, workers=workers, scheduler=scheduler, resume=resume, out=out,
                      at_deflection=None if at_deflection is None else to_core(at_deflection, "length",
                                                                                  "--at-deflection"),
                      density=to_core(density, "density", "--density"), progress=True, figures=not no_figures)
    errors = int((table["error"] != "").sum())
    rate = table.attrs["solved"] / max(table.attrs["time_s"], 1e-9) * 60
    untrusted = int((~table["trusted"].astype(bool)).sum()) if "trusted" in table else 0
    click.echo(f"model {table.attrs['model']}: {len(table)} designs ({table.attrs['solved']} solved now, "
               f"{errors} failed) in {table.attrs['time_s']:.3g} s, {rate:.3g} designs/min")
    if untrusted:
        click.echo(f"note: {untrusted} designs are not trusted (column trusted = false): their model or geometry is "
                   "not validated over their path; see the column model and docs/VALIDATION.md")
    if "meets" in table:
        click.echo(f"{int(table['meets'].sum())} designs meet {', '.join(require)} (best.csv)")
    click.echo(f"results in {out}")


@cli.command()
@click.argument("case", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--host", default="127.0.0.1", show_default=True, help="address to listen on (default: this machine)")
@click.option("--port", type=click.IntRange(0, 65535), default=0, show_default=True, help="port; 0 = a free one")
@click.option("--no-browser", is_flag=True, help="do not open the browser")
def explore(case: Path | None, host: str, port: int, no_browser: bool):
    """Explore CASE (default: a gripper finger) live in the browser: every key of the case, every result."""
    try:
        from .explore import serve

        serve(case, host=host, port=port, open_browser=not no_browser, echo=click.echo)
    except ImportError as exc:
        raise InputError("explore", f"needs the extra 'explore': pip install 'layerjam[explore]' ({exc})") from None
    except KeyboardInterrupt:  # Ctrl-C before the server took over the signal
        pass
    click.echo("layerjam explore: stopped")


def main(argv=None) -> int:
    """Entry point: run the command line and turn the package's errors into one-line messages."""
    catch_term = threading.current_thread() is threading.main_thread()  # signal handlers only go there
    previous = signal.signal(signal.SIGTERM, _terminate) if catch_term else None
    try:
        cli.main(args=argv, prog_name="layerjam", standalone_mode=False)
    except (click.exceptions.Abort, KeyboardInterrupt):
        click.echo(INTERRUPTED, err=True)
        return EXIT_INTERRUPTED
    except Terminated:
        click.echo(INTERRUPTED.replace("interrupted", "terminated"), err=True)
        return EXIT_TERMINATED
    except click.UsageError as exc:
        hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
        click.echo(f"layerjam: error: {_one_line(exc.format_message())}{hint}", err=True)
        return EXIT_INPUT
    except click.ClickException as exc:
        click.echo(f"layerjam: error: {_one_line(exc.format_message())}", err=True)
        return EXIT_INPUT
    except SolverError as exc:
        click.echo(f"layerjam: solver error: {exc}", err=True)
        return EXIT_SOLVER
    except LayerjamError as exc:
        click.echo(f"layerjam: error: {exc}", err=True)
        return EXIT_INPUT
    except OSError as exc:
        click.echo(f"layerjam: error: a file cannot be read or written: {_one_line(str(exc))}", err=True)
        return EXIT_OUTPUT
    finally:
        if catch_term:
            signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)
    return 0


def _terminate(signum, frame) -> None:
    raise Terminated()


def _one_line(text: str) -> str:
    return " ".join(text.split())


def entry() -> None:
    sys.exit(main())


if __name__ == "__main__":
    entry()
