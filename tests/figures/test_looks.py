"""What a reader sees: legends off the data, every axis labelled, titles that say what is drawn.

The figures are drawn at small sizes and checked on the artists matplotlib has laid out
(after a draw, so that constrained layout has placed them). The numbers are tested elsewhere.
"""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from rlbook import figures
from rlbook.figures import ch05_mc as chapter5

DP = ["dp-gridworld-5x5", "dp-gridworld-policy-evaluation", "dp-car-rental", "dp-gambler"]


def laid_out(figure):
    """Draw ``figure`` once (constrained layout places everything) and return its renderer."""
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return canvas.get_renderer()


def test_figure_5_4_legend_is_off_the_curves():
    figure = figures.make("mc-infinite-variance", quick=True).figure
    renderer = laid_out(figure)
    (ax,) = figure.axes
    legends = [*figure.legends, *([ax.get_legend()] if ax.get_legend() else [])]
    assert legends
    for legend in legends:
        box = legend.get_window_extent(renderer)
        assert not box.overlaps(ax.get_window_extent(renderer))  # outside the axes


def test_gambler_every_line_in_the_legend_shows():
    """Sweep 32 and the final values coincide: the one drawn under must be the wider."""
    top = figures.make("dp-gambler").figure.axes[0]  # full size: 40 sweeps, 32 among them
    lines = [line for line in top.get_lines() if not line.get_label().startswith("_")]
    for i, under in enumerate(lines):
        for over in lines[i + 1 :]:
            if np.allclose(under.get_ydata(), over.get_ydata(), atol=0.005):
                assert under.get_linewidth() > over.get_linewidth() + 1, (
                    under.get_label(),
                    over.get_label(),
                )


@pytest.mark.parametrize("which", ["car rental", "blackjack"])
def test_value_surfaces_have_every_axis_labelled(which):
    if which == "car rental":
        figure = figures.make("dp-car-rental", quick=True).figure
    else:
        figure = chapter5.blackjack_prediction(rng=0, episodes=(500, 1000), per_run=100).figure
    surfaces = [ax for ax in figure.axes if ax.name == "3d"]
    assert surfaces
    for ax in surfaces:
        assert ax.get_xlabel() and ax.get_ylabel() and ax.get_zlabel(), ax.get_title()


def test_car_rental_fits_a_page_with_readable_panels():
    figure = figures.make("dp-car-rental", quick=True).figure
    laid_out(figure)
    width, _ = figure.get_size_inches()
    assert width <= 12
    for ax in figure.axes:
        if ax.get_label() != "<colorbar>":
            assert ax.get_position().width * width >= 2.2, ax.get_title()


@pytest.mark.parametrize("name", DP)
def test_dp_titles_name_the_books_figure_and_fit_the_figure(name):
    figure = figures.make(name, quick=True).figure
    title = figure.get_suptitle()
    book = figures.spec(name).section.split(",")[0]  # "Figure 4.1", "Figures 3.2 and 3.5"
    assert title.startswith(book + ":"), title
    renderer = laid_out(figure)
    (text,) = [t for t in figure.texts if t.get_text() == title]
    box = text.get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= figure.bbox.width, title  # not cut off at the sides


def test_batch_updating_says_which_errors_are_off_its_scale():
    result = figures.make("td-batch-updating", quick=True)
    ax = result.figure.axes[0]
    top = ax.get_ylim()[1]
    high = max(result.data["td_rms"].max(), result.data["mc_rms"].max())
    assert high > top  # after the first episodes, as in the book's scale
    notes = [text.get_text() for text in ax.texts]
    assert any("off the scale" in note and f"{high:.2f}" in note for note in notes), notes


def test_figure_6_3_names_the_points_below_its_axes():
    from rlbook.figures import ch06_control as chapter6

    # two interim episodes: every interim point is far below the book's -160
    result = chapter6.interim_asymptotic(
        rng=0, interim_runs=20, interim_episodes=2, asymptotic_runs=3, asymptotic_episodes=100,
        alphas=(0.2, 1.0),
    )  # fmt: skip
    laid_out(result.figure)
    (ax,) = result.figure.axes
    notes = [text.get_text() for text in ax.texts if text.get_text().startswith("Below")]
    assert len(notes) == 1
    lowest = result.data["interim"][0, 0]
    assert lowest < -160 and f"interim Sarsa, $\\alpha$ = 0.2: {lowest:.0f}" in notes[0]
    assert "... and 3 more" in notes[0]  # 6 interim points below: 3 named
    assert ax.get_ylim() == (-160, 0)
