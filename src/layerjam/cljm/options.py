"""Options of the continuum model, with the defaults that give step-converged answers (docs/cljm.md)."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from ..options import check_options, option

#: formulation names, and what a legend calls them
FORMULATIONS = ("finite_n", "continuum", "paper")
LABELS = {"finite_n": "finite-n", "continuum": "continuum", "paper": "paper CLJM"}


@dataclass(frozen=True)
class CljmOptions:
    """Options of model "cljm", the paper's continuum layer jamming model solved by its Algorithm with bounded step
    control: the formulation (finite_n, continuum, paper), the geometry (small, large, auto), the contact law,
    the sections along s and the step control (load-factor increments, rad for rotations, layer thicknesses
    for the slip boundary).

    Pass it to `layerjam.solve(problem, "cljm", CljmOptions(formulation="continuum"))`, or the same keys as a
    dict or as the case file's [solver] table; `layerjam options cljm` lists every field with its default and
    meaning (each field's documentation is in its metadata, `layerjam.options.describe(CljmOptions)`)."""

    formulation: str = option("finite_n", "'finite_n' (default): the stack of n real sheets, slip boundary on the "
                              "real interfaces (the best validated, docs/VALIDATION.md); 'continuum': the same law for "
                              "infinitely many sheets; 'paper': the paper's CLJM as published (Eq. 9, 20), poor past "
                              "first slip; old spelling 'consistent' = 'continuum' ('finite_n' with "
                              "discrete_layers = true)", choices=FORMULATIONS + ("consistent",))
    inertia: str | None = option(None, "paper formulation only: 'paper' (default) = I_J of Eq. 20; 'blocks' = "
                                 "(b/12)(h + y_s)(h − 2y_s)², the value implied by Eq. 10 and 12",
                                 choices=(None, "paper", "blocks"))
    discrete_layers: bool | None = option(None, "old spelling: true = formulation 'finite_n', false = 'continuum' "
                                          "(with formulation 'consistent', 'continuum' or 'finite_n')",
                                          choices=(None, True, False))
    geometry: str = option("auto", "'large': the Algorithm on the current shape; 'small': the same "
                           "increments with forces on the initial shape and linear kinematics; 'auto' (default): "
                           "large for a cantilever, small on two supports (bending tests)",
                           choices=("auto", "large", "small"))
    energy: bool | None = option(None, "compute the stored energy and the friction work (Result.dissipated) at "
                                 "every step; default: when the load path has a reversal", choices=(None, True, False))
    sections: int = option(401, "number of sections along s", integer=True, low=3, high=200001)
    step_rule: str = option("trapezoid", "compliance over a step: 'trapezoid' averages 1/(E·I_J) at its two "
                            "ends (second order); 'explicit' uses the start of the step, as printed",
                            choices=("trapezoid", "explicit"))
    initial_step: float = option(0.01, "α⁰: first load-factor increment", low=0.0, low_open=True, high=1.0)
    step_factor: float = option(1.5, "β_α: the step grows by this factor after an accepted step and shrinks "
                                "by it after a rejected one", low=1.0, low_open=True, high=10.0)
    slip_step: float = option(0.4, "β_δ: largest change of y_s in one step, in layer thicknesses δ",
                              low=0.0, low_open=True)
    slip_step_floor: float = option(0.02, "the change of y_s in one step is always allowed up to this "
                                    "fraction of h, so that thin layers do not cost more (0 = paper)", low=0.0)
    max_step: float = option(0.02, "largest load-factor increment", low=0.0, low_open=True, high=1.0)
    max_rotation_step: float = option(0.05, "largest change of θ anywhere in one step, rad",
                                      low=0.0, low_open=True)
    min_step: float = option(1e-9, "smallest load-factor increment before the solver gives up",
                             low=0.0, low_open=True)
    max_steps: int = option(200000, "largest number of trial steps before the solver gives up",
                            integer=True, low=1)
    max_iterations: int = option(50, "largest number of shape iterations in one step (geometry 'large')",
                                 integer=True, low=1)
    overhangs: str = option("free", "two supports with overhangs, after the first slip: 'free' = the section law alone "
                            "(no restraint of the slip at the supports); 'restrain' = the stuck overhangs clamp the "
                            "span's curvature increments at the supports, as in the sequential-slip model of Caruso "
                            "et al. (docs/cljm.md)", choices=("free", "restrain"))
    contact_pressure: str = option("vacuum", "interface pressure of the friction limit: 'vacuum' (μ·p, the paper's) "
                                   "or 'curvature' (μ·max(p_k, 0), p_k from the curved sheets' equilibrium, "
                                   "layerjam.contact; finite_n and continuum formulations, monotonic load paths; "
                                   "docs/cljm.md)",
                                   choices=("vacuum", "curvature"))
    shear_measure: str = option("auto", "the shear force the section law sees, cantilevers: 'local' (Q of the "
                                "section) or 'outboard' (the mean of Q from the section out to the outermost load s_F, "
                                "(M(s_F) − M(s))/(s_F − s): the uniform shear the law is derived for); 'auto' "
                                "(default): 'outboard' for the finite-n and continuum formulations in large geometry "
                                "under one point force (Q = F·cos θ varies along the bent beam), else 'local' "
                                "(docs/cljm.md)",
                                choices=("auto", "local", "outboard"))

    def __post_init__(self):
        check_options(self)
        object.__setattr__(self, "formulation", _formulation(self.formulation, self.discrete_layers))
        object.__setattr__(self, "discrete_layers", self.formulation == "finite_n")
        if self.formulation != "paper" and self.inertia is not None:
            raise InputError("solver.inertia", f"belongs to the paper formulation only, got inertia = "
                             f"{self.inertia!r} with formulation = {self.formulation!r}; remove it")
        if self.formulation == "paper" and self.contact_pressure != "vacuum":
            raise InputError("solver.contact_pressure", "the paper formulation has the vacuum law only; set "
                             "formulation = \"finite_n\" or contact_pressure = \"vacuum\"")
        if self.min_step > self.max_step:
            raise InputError("solver.min_step", f"must not exceed solver.max_step = {self.max_step:g}, "
                             f"got {self.min_step:g}")

    def wants_energy(self, problem) -> bool:
        """Whether a solve of `problem` computes the energy balance (`energy`; default: when its path reverses)."""
        return not problem.is_monotonic if self.energy is None else self.energy

    @property
    def label(self) -> str:
        """What a legend calls this model ('finite-n', 'continuum', 'paper CLJM', with its non-default choices)."""
        name = LABELS[self.formulation]
        extras = [text for text, on in (("blocks I", self.inertia == "blocks"),
                                        ("small geometry", self.geometry == "small"),
                                        ("curvature contact", self.contact_pressure == "curvature")) if on]
        return f"{name}, {', '.join(extras)}" if extras else name


def _formulation(formulation: str, discrete_layers: bool | None) -> str:
    """The formulation's name from its current or old spelling (consistent + discrete_layers)."""
    if formulation == "paper":
        if discrete_layers:
            raise InputError("solver.discrete_layers", "belongs to the finite-n and continuum formulations; set "
                             "formulation = \"finite_n\" or remove it")
        return formulation
    if discrete_layers is None:
        return "continuum" if formulation == "consistent" else formulation
    return "finite_n" if discrete_layers else "continuum"
