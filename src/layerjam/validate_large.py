"""The large-deflection part of `layerjam validate` (issue 10): the paper's FEA case (n = 10) to 5.5 N and its
experiment case to 4 N with every model that has large geometry, under both contact laws (the vacuum alone, and
the interfaces pressed by the curved sheets), CalculiX with NLGEOM as far as it converges, the contact pressure
p_k/p along the beam at a few loads, and the measured facts behind the report's "which model to trust" table."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .cases import paper_experiment, paper_fea
from .result import Result
from .validate_cases import Variant, deflection_or_none

REFERENCE = "layer-wise, large, curvature contact"
FE = "CalculiX NLGEOM"


@dataclass(frozen=True)
class LargeCase:
    tag: str
    title: str
    problem: object
    loads: tuple[float, ...]  # N, the table's columns
    pressure_loads: tuple[float, ...]  # N, the panels of the p_k/p figure


def large_cases(quick: bool) -> list[LargeCase]:
    """The FEA case (n = 10) to 5.5 N and, unless `quick`, the experiment case (n = 20) to 4 N."""
    fea = (3.0, 3.6, 4.0, 4.5, 5.0, 5.5)
    out = [LargeCase("fea_n10_large", "FEA case, n = 10, large deflections", paper_fea(
        10, fea[-1], profile_load_factors=tuple(f / fea[-1] for f in fea)), fea, (4.0, 5.0, 5.5))]
    if not quick:
        experiment = (1.0, 2.0, 2.6, 3.0, 3.5, 4.0)
        out.append(LargeCase("experiment_large", "experiment case, n = 20, large deflections", paper_experiment(
            experiment[-1], profile_load_factors=tuple(f / experiment[-1] for f in experiment)), experiment,
            (2.0, 3.0, 4.0)))
    return out


def large_variants(quick: bool, layers: int):
    """Every model with large geometry, under both contact laws; CalculiX NLGEOM unless `quick` (2 mm mesh,
    displacement control: it gets past slip, force control stops there; u_z held, the 2D model of the FE
    reference: with the slab's face free the runs stop earlier and are too stiff past slip; docs/fea.md); the
    small-geometry layer-wise model for scale."""
    elements = max(200, 32 * layers)
    out = [Variant(REFERENCE, "layers", dict(geometry="large", contact_pressure="curvature", elements=elements)),
           Variant("layer-wise, large, vacuum contact", "layers", dict(geometry="large", contact_pressure="vacuum",
                                                                        elements=elements))]
    for formulation in ("finite_n", "continuum"):
        name = "finite-n" if formulation == "finite_n" else formulation
        out += [Variant(f"CLJM {name}, large, {contact} contact", "cljm",
                        dict(geometry="large", formulation=formulation, contact_pressure=contact))
                for contact in ("curvature", "vacuum")]
    out.append(Variant("CLJM paper, large", "cljm", dict(geometry="large", formulation="paper")))
    if not quick:
        out.append(Variant(FE, "calculix", dict(geometry="large", control="displacement", mesh_size=2.0,
                                                 out_of_plane="held")))
    out.append(Variant("layer-wise, small geometry", "layers", dict(geometry="small", elements=elements), extra=True))
    return out


def large_section(case: LargeCase, solved, failures: list[str], skipped: list[str], folder: Path) -> tuple[str, dict]:
    """The report's text for one case, its figures written to `folder`, and the measured facts (fractions)."""
    from .plot import _pyplot, plot_contact_pressure, plot_curve

    plt = _pyplot()
    lines = [f"### {case.title}", ""]
    by_label = {v.label: r for v, r in solved}
    reference = by_label.get(REFERENCE)
    if reference is None:
        return "\n".join(lines + [f"The reference ({REFERENCE}) did not solve this case."] +
                         [f"Failed to solve: {f}" for f in failures] + [""]), {}
    peak = case.loads[-1]
    ax = plot_curve([r for _, r in solved])
    ax.set_xlim(0, 1.3 * reference.deflection_at(force=peak))
    ax.set_title(case.title)
    ax.figure.savefig(folder / f"{case.tag}_curve.png", dpi=110, bbox_inches="tight")
    plt.close(ax.figure)
    pressed = [r for v, r in solved if v.options.get("contact_pressure") == "curvature"]
    fig = plot_contact_pressure(pressed, [f / peak for f in case.pressure_loads])
    fig.savefig(folder / f"{case.tag}_pressure.png", dpi=110, bbox_inches="tight")
    plt.close(fig)

    ref = {f: reference.deflection_at(force=f) for f in case.loads}
    lines += [f"Tip deflection (mm) and its difference to the {REFERENCE} model (— where a run stopped before "
              f"that load; {FE} under displacement control, interpolated between its increments).", "",
              "| model | " + " | ".join(f"{f:g} N" for f in case.loads) + " | run time |",
              "|" + "---|" * (len(case.loads) + 2)]
    diffs: dict[str, dict[float, float]] = {}
    for v, r in solved:
        cells = []
        for f in case.loads:
            d = deflection_or_none(r, f)
            if d is None:
                cells.append("—")
            elif v.label == REFERENCE:
                cells.append(f"{d:.3f}")
            else:
                diffs.setdefault(v.label, {})[f] = d / ref[f] - 1
                cells.append(f"{d:.3f} ({100 * (d / ref[f] - 1):+.1f} %)")
        lines.append(f"| {v.label} | " + " | ".join(cells) + f" | {r.info['wall_time_s']:.3g} s |")
    tip = abs(float(reference.fields["theta"][reference.step_at(1.0)][-1]))
    lines += ["", f"At {peak:g} N the {REFERENCE} model's tip has rotated {tip:.3f} rad ({np.degrees(tip):.0f}°) and "
              f"deflected {ref[peak] / case.problem.beam.length:.2f} L; its first slip is at "
              f"{reference.first_slip:.3g} N.", "", f"![curves](images/validation/{case.tag}_curve.png)", ""]
    lines += ["Interface pressure p_k/p, largest and smallest over the interfaces and the beam:", "",
              "| model | " + " | ".join(f"{f:g} N" for f in case.loads) + " |", "|" + "---|" * (len(case.loads) + 1)]
    for r in pressed:
        cells = []
        for f in case.loads:
            step = np.flatnonzero(np.abs(r.load - f) <= 1e-6 * peak)
            if step.size == 0:
                cells.append("—")
                continue
            ratio = r.interface_pressure(int(step[0]))[1] / case.problem.pressure
            cells.append(f"{ratio.max():.2f} / {ratio.min():.2f}")
        lines.append(f"| {r.label} | " + " | ".join(cells) + " |")
    lines += ["", f"![contact pressure](images/validation/{case.tag}_pressure.png)", ""]
    lines += [f"Not solved, does not apply: {note}" for note in skipped] + ([""] if skipped else [])
    lines += [f"Stopped or failed: {failure}" for failure in failures] + ([""] if failures else [])
    return "\n".join(lines), _facts(case, reference, diffs, by_label)


def _facts(case: LargeCase, reference: Result, diffs: dict[str, dict[float, float]], by_label) -> dict:
    """Largest |difference| to the reference before and after its first slip, per model, and the load each
    model reached (N)."""
    facts: dict = {"peak": case.loads[-1]}
    for label, per in diffs.items():
        before = [abs(v) for f, v in per.items() if f < reference.first_slip]
        after = [abs(v) for f, v in per.items() if f >= reference.first_slip]
        facts[label] = dict(before=max(before, default=np.nan), after=max(after, default=np.nan),
                            reached=float(np.max(by_label[label].load)))
    return facts


def trust_rows(facts: list[dict]) -> list[str]:
    """The large-deflection rows of the "which model to trust" table, with the measured numbers."""
    def worst(label, key):
        values = [f[label][key] for f in facts if label in f and np.isfinite(f[label][key])]
        return 100 * max(values) if values else np.nan

    finite, vacuum = "CLJM finite-n, large, curvature contact", "layer-wise, large, vacuum contact"
    cells = [f"{worst(label, 'before'):.1f} %" for label in (finite, vacuum, "CLJM paper, large")]
    gap = worst(finite, "after")
    fast = ("`cljm` finite-n with `contact_pressure = \"curvature\"` as its fast equal" if gap < 3 else
            "`cljm` finite-n with `contact_pressure = \"curvature\"` for trends only (softer as the beam rotates, "
            "cause not identified: docs/cljm.md, Limits)")
    fe = [f for f in facts if FE in f]
    reach = "; ".join(f"{f[FE]['reached']:.3g} N of {f['peak']:g} N" for f in fe)
    checked = (f"CalculiX NLGEOM with the bag film over the stepped free end and u_z held (2 mm elements: reached "
               f"{reach}; within {worst(FE, 'before'):.1f} % before first slip) follows the curvature law past it "
               f"(within {worst(FE, 'after'):.1f} % where it converges; on finer meshes to full slip: the section "
               "'Contact law in large deflection' below, docs/fea.md)" if fe else
               "CalculiX NLGEOM is not run in this report (`layerjam validate` without `--quick` runs it)")
    return [
        f"| large deflections, before first slip | `cljm` (finite-n, `geometry = \"large\"`, the default for a "
        f"cantilever) in milliseconds, or `layers` with `geometry = \"large\"` | finite-n within {cells[0]}, the "
        f"vacuum law within {cells[1]}, the paper's CLJM within {cells[2]} of the layer-wise model with the "
        f"curvature law |",
        f"| large deflections, past first slip | `layers`, `geometry = \"large\"`, `contact_pressure = "
        f"\"curvature\"`; {fast} (what `model = \"auto\"` and every door use in large geometry unless "
        f"`contact_pressure` is set) | finite-n with the curvature law within {gap:.1f} %; the vacuum law alone "
        f"(the paper's assumption, `contact_pressure = \"vacuum\"`) is softer by up to "
        f"{worst(vacuum, 'after'):.0f} %. {checked} |",
        "| p_k ≤ 0 flagged (the sheets would separate) | none of these models: they keep the sheets in contact | "
        "the flag names the interface, the place and the load |",
    ]
