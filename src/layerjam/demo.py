"""`layerjam demo`: the paper's two cases solved with every model that runs in seconds, with figures and the
printed tables in summary.md."""

from __future__ import annotations

import time
from pathlib import Path

from . import models
from .capabilities import features
from .cases import caruso_strip, paper_experiment, paper_fea
from .export import write_result
from .files import atomic_directory, slug
from .planner import plan, solve_plan

FEA_LOADS = (3.0, 4.0, 5.5)
EXPERIMENT_LOADS = (1.0, 2.0, 3.0, 4.0)
BENDING_LOADS = (4.0, 7.0, 9.0)


def _bending_variants():
    """(label, model, options) of the three-point bending case: the peer models, the continuum models, layers."""
    cljm = models.get("cljm")
    out = [(label, models.get(name), models.get(name).options_type()) for label, name in
           (("classic bounds", "classic"), ("sequential slip (Caruso)", "sequential"))]
    out += [("paper CLJM, small", cljm, cljm.options_type(geometry="small", formulation="paper")),
            ("finite-n, small", cljm, cljm.options_type(geometry="small", formulation="finite_n")),
            ("finite-n, overhangs restrain", cljm, cljm.options_type(geometry="small", overhangs="restrain"))]
    layers = models.get("layers")
    return out + [("layers, small", layers, layers.options_type(geometry="small"))]


def _variants():
    """(label, model, options) of the cantilever cases: the continuum models and the layer-wise model, in small and
    large geometry."""
    cljm = models.get("cljm")
    out = [("paper CLJM, large", cljm, cljm.options_type(formulation="paper")),
           ("paper CLJM, small", cljm, cljm.options_type(geometry="small", formulation="paper")),
           ("continuum, small", cljm, cljm.options_type(geometry="small", formulation="continuum")),
           ("finite-n, small", cljm, cljm.options_type(geometry="small", formulation="finite_n")),
           ("finite-n, large", cljm, cljm.options_type(geometry="large", formulation="finite_n")),
           ("finite-n, large, curvature contact", cljm,
            cljm.options_type(geometry="large", formulation="finite_n", contact_pressure="curvature"))]
    layers = models.get("layers")
    return out + [("layers, small", layers, layers.options_type(geometry="small")),
                  ("layers, large", layers, layers.options_type(geometry="large")),
                  ("layers, large, curvature contact", layers,
                   layers.options_type(geometry="large", contact_pressure="curvature"))]


def limit_note(results, limit: float) -> str:
    """What the rows of one case say beyond `limit` (mm, half the beam's length, where the curve figure stops):
    read the large-geometry rows if there are any, else that no row is physical there."""
    if any((r.info.get("options") or {}).get("geometry") == "large" for r in results):
        return (f"small-geometry deflections beyond L/2 = {limit:g} mm are not physical: read the large-geometry "
                "rows (docs/VALIDATION.md)")
    facts = features(results[0].problem)
    able = [n for n in models.names() if models.declared(n).refusal(facts, "large") is None]
    why = (f"solve with geometry = \"large\" ({', '.join(able)}) for them" if able else
           f"no model here has large geometry for support.type = \"{facts.support}\"")
    return (f"no row is in large geometry ({why}): deflections beyond L/2 = {limit:g} mm (where the curve figure "
            "stops) are not physical")


def run_demo(out: Path, formats=("png",), dpi: int = 200) -> str:
    """Solve the demo cases, write figures (in `formats`) and tables (summary.md) into `out` atomically, return
    the printed tables."""
    cases = [
        ("fea_n10", "FEA case, n = 10", paper_fea(10, FEA_LOADS[-1], stations=(1.0, 10.0, 30.0),
                                                   profile_load_factors=tuple(f / FEA_LOADS[-1] for f in FEA_LOADS)),
         FEA_LOADS),
        ("fea_n25", "FEA case, n = 25", paper_fea(25, FEA_LOADS[-1], stations=(1.0, 10.0, 30.0),
                                                   profile_load_factors=tuple(f / FEA_LOADS[-1] for f in FEA_LOADS)),
         FEA_LOADS),
        ("experiment", "experiment, n = 20", paper_experiment(
            EXPERIMENT_LOADS[-1], profile_load_factors=tuple(f / EXPERIMENT_LOADS[-1] for f in EXPERIMENT_LOADS)),
         EXPERIMENT_LOADS),
        ("three_point", "three-point bending, Caruso's strip, n = 20", caruso_strip(
            BENDING_LOADS[-1], profile_load_factors=tuple(f / BENDING_LOADS[-1] for f in BENDING_LOADS)),
         BENDING_LOADS),
    ]
    lines = []
    with atomic_directory(out) as work:
        from .compare import advice, refined
        from .plot import comparison_figures

        for tag, title, problem, loads in cases:
            results = []
            variants = [("default", "auto", None)]
            variants += _bending_variants() if tag == "three_point" else _variants()
            for label, model, options in variants:
                started = time.perf_counter()
                chosen = plan(problem, model if isinstance(model, str) else model.name, options)
                result = solve_plan(chosen)
                result.label = f"default: {chosen.label}" if model == "auto" else label
                result.info["wall_time_s"] = time.perf_counter() - started
                results.append(result)
                folder = work / tag
                folder.mkdir(exist_ok=True)
                write_result(result, folder, figures=False, prefix=f"{slug(result.label)}_")
            limit = problem.beam.length / 2  # mm, where the curve figure stops
            comparison_figures(results, work / tag, deflection_limit=limit, formats=formats, dpi=dpi,
                               load_factors=problem.profile_load_factors, curves=[refined(r) for r in results])
            first = results[0]
            lines.append(f"{title}: Q_slip = {first.q_slip:.4f} N, Q_max = {first.q_max:.4f} N")
            width = max(34, *(len(r.label) + 1 for r in results))
            lines.append(f"  {'model':<{width}}" + "".join(f"{f'd({F:g} N)':>13}" for F in loads) + f"{'time':>11}")
            for r in results:  # the loads are requested levels of the problem: values at solved steps
                cells = "".join(f"{r.deflection_at(force=F):>10.4f} mm" for F in loads)
                lines.append(f"  {r.label:<{width}}{cells}{1e3 * r.info['wall_time_s']:>8.1f} ms")
            notes = {r.label: r.flags + [hint for hint in (advice(r),) if hint] for r in results}
            for label, text in notes.items():
                if text:  # no empty notes files
                    (work / tag / f"{slug(label)}_notes.txt").write_text("\n".join(text) + "\n", encoding="utf-8")
            lines.append(f"  notes: {sum(map(len, notes.values()))} in {tag}/*_notes.txt; {limit_note(results, limit)}")
        lines.append("deflections at the load point (mm), each at a solved step")
        (work / "summary.md").write_text("# layerjam demo\n\n```\n" + "\n".join(lines) + "\n```\n", encoding="utf-8")
    lines.append(f"figures and tables (summary.md) in {out}/")
    return "\n".join(lines)

