"""`layerjam validate`: regenerate docs/VALIDATION.md and its figures from scratch, every model side by side on
the paper's cases in small geometry, with tip-deflection differences per regime, run times, and plain sentences
about where the paper's model agrees and where it does not; then the large-deflection part (validate_large.py). The peer
models of the literature (classic bounds, Caruso's sequential slip) are rows where they apply and a note where
not; a three-point bending case (Caruso's paper strip) sits beside the paper's cantilevers."""

from __future__ import annotations

import csv
import os
import tempfile
import textwrap
from pathlib import Path

import numpy as np

from .cases import paper_fea
from .files import atomic_directory
from .validate_cases import (
    REFERENCE,
    SHARED,
    Case,
    cases,
    deflection_or_none,
    regime,
    shear_per_load,
    solve_variants,
    variants,
)
from .validate_contact import section as contact_section
from .validate_large import REFERENCE as LARGE_REFERENCE
from .validate_large import large_cases, large_section, large_variants, trust_rows


def _warm_up() -> None:
    """Load the optional compiled kernels (the extra `fast`: numba's cache, or a compilation of some seconds once)
    before any row is timed, so that no run time includes it."""
    from .cljm import CljmOptions
    from .cljm import solve as cljm_solve

    for options in (CljmOptions(formulation="paper"), CljmOptions(contact_pressure="curvature")):
        cljm_solve(paper_fea(10, 4.0), options)


def run_validation(out: Path, quick: bool = False, log=print) -> Path:
    """Solve every case with every model, write `out/VALIDATION.md` and `out/images/validation/*.png`."""
    out = Path(out)
    _warm_up()
    small = [(case, solve_variants(case.tag, case.problem, variants(quick, case.tag, case.problem.beam.layers), log))
             for case in cases(quick)]
    large = [(case, solve_variants(case.tag, case.problem, large_variants(quick, case.problem.beam.layers), log))
             for case in large_cases(quick)]
    images = out / "images" / "validation"
    with atomic_directory(images) as work:
        sections = [_case_section(case, *runs, work) for case, runs in small]
        written = [large_section(case, *runs, work) for case, runs in large]
    contact = contact_section(quick, log)
    text = _report(sections, [text for text, _ in written], [facts for _, facts in written], quick) + "\n" + contact
    _write_atomic(out / "VALIDATION.md", text)
    return out / "VALIDATION.md"


def _shared_curves(case: Case) -> list[tuple[str, np.ndarray, np.ndarray]]:
    if case.tag != "fea_n10" or not SHARED.is_dir():
        return []
    curves = []
    for name, label in (("opensees_paper_fea_n10.csv", "OpenSees stack (shared)"),
                        ("calculix_paper_fea_n10.csv", "CalculiX bricks (shared)")):
        path = SHARED / name
        if path.exists():
            with path.open() as f:
                rows = list(csv.DictReader(f))
            curves.append((label, np.array([float(r["tip_deflection_mm"]) for r in rows]),
                           np.array([float(r["tip_force_N"]) for r in rows])))
    return curves


def _case_section(case: Case, solved, failures: list[str], skipped: list[str], folder: Path) -> str:
    from .plot import _pyplot, plot_curve, plot_profiles

    plt = _pyplot()
    results = [r for _, r in solved]
    lines = [f"## {case.title}", ""]
    if not results:
        return "\n".join(lines + [f"Not solved, does not apply: {note}" for note in skipped] +
                         [f"Failed to solve: {failure}" for failure in failures] + [""])
    reference = next((r for v, r in solved if v.label == REFERENCE), None)
    shared = _shared_curves(case)
    ax = plot_curve(results, reference=shared)
    peak = case.loads[-1]
    finals = [d for v, r in solved if not v.extra and (d := deflection_or_none(r, peak)) is not None]
    shown = reference.deflection_at(1.0) if reference is not None else min(finals)  # the stiffest model
    ax.set_xlim(0, max(shown, 1e-9) * 1.3)
    ax.set_title("\n".join(textwrap.wrap(case.title, 64)), fontsize=8)  # the figure is narrow
    ax.figure.savefig(folder / f"{case.tag}_curve.png", dpi=110)
    plt.close(ax.figure)
    with_profiles = [r for v, r in solved if r.profiles and not v.extra]
    levels = [f / peak for f in case.profile_loads]
    if with_profiles:
        for quantity in ("tau", "sigma"):
            fig = plot_profiles(with_profiles, quantity, levels)
            fig.savefig(folder / f"{case.tag}_profiles_{quantity}.png", dpi=100)
            plt.close(fig)

    fe = next((v for v, _ in solved if v.model == "calculix"), None)
    mesh = f" CalculiX with {fe.options['mesh_size']:g} mm elements{_control_note(fe.options)}." if fe else ""
    ratio = shear_per_load(case.problem)
    what = "Tip deflection" if ratio == 1 else "Load-point deflection"
    against = f"its difference to the {REFERENCE} model" if reference is not None else \
        f"no differences: the {REFERENCE} reference did not solve this case"
    lines += [f"Q_slip = {results[0].q_slip:.4f} N; the paper's Q_max = {results[0].q_max:.4f} N (regimes by the "
              f"largest shear force, {ratio:g} × the load). {what} (mm) and {against} (small deflections unless "
              f"marked).{mesh}", ""]
    head = "| model | " + " | ".join(f"{f:g} N ({regime(f, results[0])})" for f in case.loads) + " | run time |"
    lines += [head, "|" + "---|" * (len(case.loads) + 2)]
    ref = {f: reference.deflection_at(force=f) for f in case.loads} if reference is not None else {}
    diffs: dict[str, dict[str, float]] = {}
    for v, r in solved:
        cells = []
        for f in case.loads:
            d = deflection_or_none(r, f)
            if d is None:  # a partial result: the solver stopped before this load
                cells.append("—")
                continue
            if v.label == REFERENCE or not ref:
                cells.append(f"{d:.4f}")
                continue
            rel = d / ref[f] - 1
            cells.append(f"{d:.4f} ({100 * rel:+.1f} %)")
            if not v.extra:
                key = regime(f, results[0])
                diffs.setdefault(v.label, {})[key] = max(diffs.get(v.label, {}).get(key, 0.0), abs(rel))
        lines.append(f"| {v.label} | " + " | ".join(cells) + f" | {r.info['wall_time_s']:.3g} s |")
    for label, d, force in shared:
        cells = [f"{np.interp(f, force, d):.4f} ({100 * (np.interp(f, force, d) / ref[f] - 1):+.1f} %)"
                 if force.min() <= f <= force.max() and ref else "—" for f in case.loads]
        lines.append(f"| {label} | " + " | ".join(cells) + " | — |")
    lines += ["", f"![curves](images/validation/{case.tag}_curve.png)", ""]
    if with_profiles:
        lines += [f"![τ profiles](images/validation/{case.tag}_profiles_tau.png)", "",
                  f"![σ profiles](images/validation/{case.tag}_profiles_sigma.png)", ""]
    firsts = [f"{v.label} {r.first_slip:.3g} N" for v, r in solved if not v.extra and np.isfinite(r.first_slip)]
    if firsts:
        lines += ["First slip: " + "; ".join(firsts) + ".", ""]
    if diffs:
        lines += ["Largest difference to the layer-wise model per regime:", ""]
        regimes = ["full jamming", "half slipping", "full slipping"]
        lines += ["| model | " + " | ".join(regimes) + " |", "|---|---|---|---|"]
        for label, per in diffs.items():
            lines.append(f"| {label} | " + " | ".join(f"{100 * per[k]:.1f} %" if k in per else "—"
                                                      for k in regimes) + " |")
        lines += ["", _verdict(diffs), ""]
    lines += [f"Not solved, does not apply: {note}" for note in skipped] + ([""] if skipped else [])
    lines += [f"Failed to solve: {failure}" for failure in failures] + ([""] if failures else [])
    fe = next((r for v, r in solved if v.model == "calculix"), None)
    if fe is not None and fe.flags:
        lines += ["CalculiX flags: " + "; ".join(fe.flags), ""]
    return "\n".join(lines)


def _control_note(options: dict) -> str:
    """How the CalculiX row was loaded, for the case's header sentence."""
    if options.get("control") != "displacement":
        return ", force control"
    cap = options.get("target_deflection") or 0
    return (f", displacement control (the load point's deflection prescribed, the load its reaction; stick slope "
            f"{options.get('stick_slope', 10):g}·E/δ; the curve interpolated between increments at the loads shown"
            + (f"; prescribed up to {cap:g} mm at most, to keep the run in minutes" if cap else "") + ")")


def _verdict(diffs: dict[str, dict[str, float]]) -> str:
    """Plain sentences on the largest differences per regime, for the models that solved the case."""
    def worst(label, key):
        return 100 * diffs.get(label, {}).get(key, float("nan"))

    paper, blocks, consistent, finite = ("CLJM paper (Eq. 20)", "CLJM paper, blocks I", "CLJM consistent",
                                         "CLJM finite-n")
    parts = []
    cljm = [k for k in diffs if k.startswith("CLJM") and "full jamming" in diffs[k]]
    if cljm:
        jammed = max(worst(k, "full jamming") for k in cljm)
        parts.append(f"In full jamming the continuum formulations agree with the layer-wise model within "
                     f"{jammed:.2f} %.")
    if all(k in diffs for k in (paper, blocks, consistent, finite)):
        parts += [
            f"In half slipping the paper's CLJM is off by up to {worst(paper, 'half slipping'):.0f} % (with the "
            f"blocks inertia {worst(blocks, 'half slipping'):.0f} %), the consistent formulation by up to "
            f"{worst(consistent, 'half slipping'):.1f} % and the finite-n variant by "
            f"{worst(finite, 'half slipping'):.1f} %.",
            f"In full slipping: paper {worst(paper, 'full slipping'):.0f} %, consistent "
            f"{worst(consistent, 'full slipping'):.0f} %, finite-n {worst(finite, 'full slipping'):.1f} %.",
        ]
    for label, name in (("classic bounds", "The classic bilinear curve"),
                        ("sequential (Caruso 2023)", "The sequential-slip model")):
        if label in diffs:
            per = ", ".join(f"{100 * v:.0f} % in {k}" for k, v in diffs[label].items())
            parts.append(f"{name} differs by up to {per}.")
    if "CalculiX" in diffs:
        fe = max(diffs["CalculiX"].values())
        parts.append(f"CalculiX agrees with the layer-wise model within {100 * fe:.1f} % at every load shown.")
    return " ".join(parts)


def _report(sections: list[str], large: list[str], facts: list[dict], quick: bool) -> str:
    intro = f"""# Validation

Generated by `layerjam validate{' --quick' if quick else ''}` (do not edit by hand). Every model solves the same
problem. The first part compares small deflections (`geometry = "small"`); the reference is the project's
layer-wise stick–slip model (n real layers, tested against closed forms, energy balance and an independent OpenSees
stack); CalculiX is an independent finite-element check with frictional contact, and the curves in
`shared/reference-data` come from codes nobody here wrote (OpenSees and CalculiX). Regimes are named by the paper's
section law (Q_slip, Q_max); a real stack of n layers enters full slipping later. The second part, "Large
deflections", runs every model that has large geometry under both contact laws.

## Which model to trust

| situation | use | why (measured below) |
|---|---|---|
| full jamming (below first slip), small deflections | any model | all agree within a fraction of a percent |
| half slipping, small deflections | `cljm` finite-n (`formulation = "finite_n"`, the default) for any n ≥ 2, or \
`layers`; `"continuum"` for many layers away from full slip | not the paper's CLJM: its slip zone (Eq. 9) is too \
wide and its stiffness (Eq. 20) too high |
| full slipping, small deflections | `cljm` finite-n or `layers` | the paper's shear law leaves μp there |
| stresses near the clamp and the free end | `calculix` | the beam models have no clamp boundary layer; the \
CalculiX first-slip load of a cantilever is a mesh artefact of the clamp (its curve is not affected) |
| bending tests with overhangs, past first slip | `layers` | it alone represents the stuck overhangs restraining \
the slip at the supports; `overhangs = "restrain"` and the sequential model bracket it from the stiff side \
(within about 15 % on Caruso's strip), the continuum model's default free reading from the soft side |
"""
    intro += "\n".join(trust_rows(facts)) + "\n"
    intro += """
The peer models of the literature are rows too (docs/peers.md): the classic bounds (jammed up to the first slip of
the section law, then the free sheets) on every support, and Caruso et al.'s sequential slip (2023) for three-point
bending and the tip-loaded cantilever with even n; where a model does not apply, the case says so.
"""
    if quick:
        intro += ("\n*Quick version: n = 10 and the three-point case only, coarse FE mesh, no FE in large "
                  "deflections (the CI runs this so that it cannot rot).*\n")
    part = f"""## Large deflections

The cantilevers of the paper bent far (issue 10, docs/large-deflections.md): every model with `geometry = "large"`,
under the vacuum law (friction limit μ·p) and the curvature law (`contact_pressure = "curvature"`: μ·p_k, with p_k the
pressure that equilibrium of the curved sheets gives, p_k = p − κ·(S_k − f_k·N)/b). The reference here is the
{LARGE_REFERENCE} model (co-rotational, every sheet its own axial displacement, tested against elasticas in its
stuck and frictionless limits). CalculiX with NLGEOM (displacement control) has neither model's contact
assumption, but without the bag's film its pressed contact stiffens the stack in proportion to p (docs/fea.md): in
this part it checks full jamming, not the slipped stack. The last section, "Contact law in large deflection", runs
it with the film over the stepped free end, in which the contact pressure emerges from contact, through slip. The
small-geometry layer-wise curve is shown for scale.
"""
    return intro + "\n" + "\n".join(sections) + "\n" + part + "\n" + "\n".join(large)


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
