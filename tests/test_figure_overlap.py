"""Every figure layerjam writes passes the overlap checker (tests/figure_check.py), which is shown to catch a
legend over data, text over text and text cut at the figure's edge (the demo's figures: tests/test_demo_run.py)."""


import numpy as np

from figure_check import problems
from layerjam.plot import _pyplot


def test_the_checker_finds_a_legend_over_data_text_over_text_and_a_cut_label():
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(3.5, 2.6))
    x = np.linspace(0, 1, 50)
    ax.plot(x, x, label="a line through the middle")
    ax.legend(loc="center")
    ax.text(0.1, 0.9, "one note", transform=ax.transAxes)
    ax.text(0.12, 0.9, "another note", transform=ax.transAxes)
    fig.text(0.95, 0.5, "a label cut at the edge")
    found = problems(fig)
    assert any(p.startswith("legend over data") for p in found), found
    assert any(p.startswith("text over text") for p in found), found
    assert any(p.startswith("outside the figure") for p in found), found
    plt.close(fig)


def test_the_checker_passes_a_clean_figure():
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(3.5, 2.6), layout="constrained")
    x = np.linspace(0, 1, 50)
    ax.plot(x, x, "o-", ms=2, label="a line")
    fig.legend(loc="outside lower center")
    ax.set_xlabel("x (mm)")
    assert problems(fig) == []
    plt.close(fig)


def test_fit_figures_are_clean_smooth_and_on_the_data():
    """fit.png: the fitted curve through many solved steps, the fitted values in the legend, axes on the data and
    the fitted curve (not on a far-off start), a short title; residuals.png clean too."""
    import dataclasses

    import layerjam as lj
    from layerjam.design.data import from_arrays
    from layerjam.design.fit_figures import fit_figure, residual_figure
    from layerjam.design.fitting import fit

    beam = lj.Beam(length=60, width=15, height=4, layers=8, youngs_modulus=1000, friction=0.4)
    loads = np.linspace(0.1, 1.6, 16)
    truth = lj.Problem(beam=beam, pressure=0.08, loads=lj.Loads(tip_force=(0, -1.6)),
                       profile_load_factors=tuple(loads / 1.6))
    made = lj.solve(truth, "layers")
    d = made.deflection[[made.step_at(a) for a in truth.profile_load_factors]]
    start = dataclasses.replace(truth, beam=dataclasses.replace(beam, youngs_modulus=300, friction=0.1),
                                profile_load_factors=())
    result = fit(start, from_arrays(loads, d), refine=1, restarts=0)
    fig = fit_figure(result, result.sets[0])
    assert problems(fig) == []
    ax = fig.axes[0]
    fitted = next(line for line in ax.get_lines() if line.get_label().startswith("fitted"))
    assert "E = 1000 MPa" in fitted.get_label() or "E = 999" in fitted.get_label()
    assert len(fitted.get_xdata()) >= 100 and len(ax.get_title()) < 40
    assert ax.get_xlim()[1] < 1.1 * max(np.max(d), np.max(fitted.get_xdata()))  # the start runs to 3× farther
    assert problems(residual_figure(result)) == []


def test_grid_layout_leaves_other_figures_to_constrained_layout():
    """A colorbar, a suptitle, a figure text or a legend of the figure not below the panels: grid_layout places
    nothing and says so (write_figure then runs constrained layout); a plain grid it places."""
    from layerjam.plot import bare_figures, new_figure
    from layerjam.plot_layout import grid_layout

    def grid():
        fig = new_figure((3.5, 2.6))
        axes = fig.subplots(1, 2)
        axes[0].plot([0, 1], [0, 1], label="a line")
        return fig, axes

    with bare_figures():
        others = []
        fig, axes = grid()
        fig.colorbar(axes[0].pcolormesh(np.eye(2)), ax=axes[0])
        others.append(fig)
        for add in (lambda f: f.suptitle("a title"), lambda f: f.text(0.5, 0.5, "a note"),
                    lambda f: f.legend(loc="outside right upper")):
            fig, _ = grid()
            add(fig)
            others.append(fig)
        assert [grid_layout(f) for f in others] == [False] * 4
        fig, axes = grid()
        before = axes[0].get_position().bounds
        fig.legend(loc="outside lower center")
        assert grid_layout(fig) and axes[0].get_position().bounds != before
