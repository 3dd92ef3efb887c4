"""The contact-law verdict of `layerjam validate` (issue 21): the layer-wise model in large geometry with the vacuum
law (the interfaces pressed by p alone, the paper's assumption) and with the curvature law (p_k = p − κ·(S_k −
f_k·N)/b) against CalculiX NLGEOM, in which the contact pressure emerges from contact (displacement control, the
bag's film over the stepped free end: `fea.reference`), at loads through first slip, half slipping and full
slipping of the FE's interfaces; the verdict names the law the FE supports past slip, and the contact pressure
along the beam sits beside the curvature law's.

`section(quick)` is the report's section: the paper's FEA case with four sheets (2 mm elements, about 6 s of ccx;
4 mm is too coarse past full slip with u_z held, docs/fea.md) and, unless `quick`, with ten (0.5 mm, to 5.5 N,
about 4 min)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from .cases import paper_fea
from .fea.reference import OPTIONS, Comparison, compare
from .problem import Problem

LAWS = ("vacuum", "curvature")


@dataclass(frozen=True)
class ContactCase:
    """`loads` (N, the table's rows, through slip) and `profile_loads` (N, the pressure profiles) on `problem`, the FE
    with `mesh_size` (mm)."""

    title: str
    problem: Problem
    loads: tuple[float, ...]
    profile_loads: tuple[float, ...]
    mesh_size: float


def contact_cases(quick: bool) -> list[ContactCase]:
    """The FEA case with four sheets to 4.2 N (first slip near 3.3 N, 83 % of the FE's contact nodes slipping at the
    end) and, unless `quick`, with ten to 5.5 N (85 % slipping; 0.5 mm elements: the FE converges at first order in
    the mesh past full slip, docs/fea.md)."""
    four = ContactCase("FEA case, n = 4", paper_fea(4, 4.2), (2.0, 3.0, 3.5, 4.0, 4.2), (3.5, 4.0, 4.2), 2.0)
    if quick:
        return [four]
    ten = ContactCase("FEA case, n = 10", paper_fea(10, 5.5), (3.0, 3.5, 4.0, 4.25, 4.5, 4.75, 5.0, 5.25, 5.5),
                      (4.0, 4.75, 5.5), 0.5)
    return [four, ten]


@dataclass
class Verdict:
    """The comparison of one case, the largest |FE/law − 1| past the FE's first slip per law (NaN with no FE
    increment past slip) and the law closer to the FE there ("" if none)."""

    case: ContactCase
    comparison: Comparison
    worst: dict[str, float]
    law: str


def verdict(case: ContactCase) -> Verdict:
    """Run the FE reference and both laws on `case` and judge them past slip."""
    out = compare(case.problem, case.loads, case.profile_loads, dataclasses.replace(OPTIONS, mesh_size=case.mesh_size))
    past = [row for row in out.rows if row[2] > 0]  # the FE's contact nodes slip
    worst = {law: max((abs(row[1] / row[3 + i] - 1) for row in past), default=float("nan"))
             for i, law in enumerate(LAWS)}
    law = min(LAWS, key=lambda name: worst[name]) if past else ""
    return Verdict(case, out, worst, law)


def section(quick: bool, log: Callable[[str], None] = print) -> str:
    """The report's contact-law section (markdown) on `contact_cases(quick)`."""
    verdicts = []
    for case in contact_cases(quick):
        log(f"contact law: {case.title}, CalculiX NLGEOM reference ({case.mesh_size:g} mm)")
        verdicts.append(verdict(case))
    return section_of(verdicts)


def section_of(verdicts: list[Verdict]) -> str:
    """The section's text: one line of verdict over the cases, then per case the table of tip deflections and
    deviations, its verdict and the contact pressure profiles."""
    lines = ["## Contact law in large deflection: the FE reference", "", _summary(verdicts), ""]
    for v in verdicts:
        lines += _case_lines(v)
    return "\n".join(lines)


def _summary(verdicts: list[Verdict]) -> str:
    decided = [v for v in verdicts if v.law]
    if not decided:
        return "No verdict: the FE reference stopped before slip on every case."
    laws = {v.law for v in decided}
    if len(laws) > 1:
        return "No single verdict: the FE reference supports different laws on different cases (below)."
    law = laws.pop()
    other = next(name for name in LAWS if name != law)
    spans = "; ".join(f"{v.case.title}: {100 * v.worst[law]:.1f} % against {100 * v.worst[other]:.1f} %"
                      for v in decided)
    return (f"**Verdict: the FE reference supports the {law} law.** Past the FE's first slip the layer-wise model "
            f"with the {law} law stays closest to CalculiX NLGEOM (largest deviation, {law} against {other} law: "
            f"{spans}).")


def _case_lines(v: Verdict) -> list[str]:
    out, case = v.comparison, v.case
    stop = f"stopped at {out.stopped_at:.3g} N ({out.error})" if out.error else f"reached {out.stopped_at:.3g} N"
    lines = [f"### {case.title}, {case.mesh_size:g} mm elements", "",
             f"CalculiX NLGEOM under displacement control with the bag film ({stop}, {out.seconds:.0f} s) against "
             "the layer-wise model in large geometry. Tip deflection (mm) and the FE's difference to each law; "
             "slipping: the FE's share of contact nodes that slip.", "",
             "| load (N) | slipping | FE | vacuum law | curvature law | FE − vacuum | FE − curvature |",
             "|---|---|---|---|---|---|---|"]
    for load, fe, share, vacuum, curvature in out.rows:
        lines.append(f"| {load:.3g} | {100 * share:.0f} % | {fe:.4f} | {vacuum:.4f} | {curvature:.4f} | "
                     f"{100 * (fe / vacuum - 1):+.1f} % | {100 * (fe / curvature - 1):+.1f} % |")
    if v.law:
        other = next(name for name in LAWS if name != v.law)
        lines += ["", f"Past slip the {v.law} law is closest: within {100 * v.worst[v.law]:.1f} % (the {other} "
                  f"law: up to {100 * v.worst[other]:.1f} %)."]
    else:
        lines += ["", "No FE increment past slip: no verdict on this case."]
    if out.profiles:
        lines += ["", "Contact pressure p_c/p along the beam: the FE's mean [smallest, largest] over the interfaces "
                  "against the curvature law's p_k/p (mean over the interfaces; the vacuum law: 1).", "",
                  "| load (N) | s (mm) | FE | curvature law |", "|---|---|---|---|"]
        lines += [f"| {load:.3g} | {s:g} | {mean:.3f} [{low:.3f}, {high:.3f}] | {law:.3f} |"
                  for load, s, mean, low, high, law in out.profiles]
    return lines + [""]
