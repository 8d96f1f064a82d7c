"""The prediction figures of chapters 6, 7 and 12, tested on the numbers they plot.

Quick sizes and the declared seeds. Each assertion is a claim of the book about its figure
(or an equivalence of the notes), with margins measured over nine seeds at the quick size:
the smallest margin seen is at least twice the one asserted. Every figure is made once per
module (about 25 s in all).
"""

import numpy as np
import pytest

from rlbook import figures

CHAPTER_6_7 = ["td-random-walk", "td-batch-updating", "nstep-random-walk"]
CHAPTER_12 = [
    "lambda-return-random-walk",
    "td-lambda-random-walk",
    "true-online-random-walk",
    "traces-compared",
]


@pytest.fixture(scope="module")
def made():
    """Every figure of this file at its quick size, made once (name -> FigureResult)."""
    cache = {}

    def make(name):
        if name not in cache:
            cache[name] = figures.make(name, quick=True)
        return cache[name]

    return make


def column(data, alpha):
    """The index of step size ``alpha`` in a sweep's ``alphas``."""
    return int(np.flatnonzero(np.isclose(data["alphas"], alpha))[0])


def test_the_prediction_figures_are_registered_after_dynamic_programming():
    names = figures.names()
    ours = [name for name in names if name in CHAPTER_6_7 + CHAPTER_12]
    assert ours == CHAPTER_6_7 + CHAPTER_12
    assert names.index("dp-gambler") < names.index("td-random-walk")
    for name, figure in zip(
        ours,
        [
            "Example 6.2",
            "Figure 6.2",
            "Figure 7.2",
            "Figure 12.3",
            "Figure 12.6",
            "Figure 12.8",
            "12.5",
        ],
        strict=True,
    ):
        declared = figures.spec(name)
        assert figure in declared.section and declared.full and declared.quick
    # the sweeps share one seed, so their equal settings play the same episodes
    assert len({figures.spec(name).seed for name in ours[2:]}) == 1


def test_random_walk_figure_shows_example_6_2(made):
    data = made("td-random-walk").data
    true, estimates = data["true_values"], data["estimates"]
    np.testing.assert_allclose(true, np.arange(1, 6) / 6)
    assert data["snapshots"].tolist() == [0, 1, 10, 100]
    assert np.all(estimates[0] == 0.5)
    # After the first episode only the state it left from has changed, by alpha * 0.5
    # (V(A) -> 0.45 on the left, V(E) -> 0.55 on the right): every other TD error was 0.
    changed = np.flatnonzero(estimates[1] != 0.5)
    assert changed.size == 1 and changed[0] in (0, 4)
    assert abs(estimates[1, changed[0]] - 0.5) == pytest.approx(0.05)
    assert np.abs(estimates[3] - true).max() < 0.2  # after 100 episodes: close
    td_end, mc_end = data["td_rms"][:, -1], data["mc_rms"][:, -1]
    assert td_end.min() < mc_end.min() - 0.02  # TD's best below MC's best at 100 episodes
    assert data["td_rms"][:, 0] == pytest.approx(data["mc_rms"][0, 0])  # same start, 0.236
    assert data["td_rms"][0, 0] == pytest.approx(np.sqrt(np.mean((0.5 - true) ** 2)))


def test_batch_updating_figure_shows_figure_6_2(made):
    data = made("td-batch-updating").data
    assert bool(data["converged"])
    td, mc = data["td_rms"][20:], data["mc_rms"][20:]
    assert np.all(td < mc)  # batch TD below batch MC at every episode from 20 on
    assert np.mean(mc - td) > 0.01
    assert data["td_rms"][0] == pytest.approx(data["mc_rms"][0])


@pytest.mark.slow  # a step-size sweep: 10-20 s
def test_nstep_figure_shows_figure_7_2(made):
    result = made("nstep-random-walk")
    data = result.data
    n, rms = data["n"], data["rms"]
    assert n.tolist() == [2**k for k in range(10)]
    best = np.nanmin(rms, axis=1)
    assert n[np.argmin(best)] in (2, 4, 8)  # an intermediate n is best (n = 4 in the book)
    assert best[0] > best.min() + 0.05  # one-step TD is not
    assert 0.2 < best.min() < 0.32  # the book's best is about 0.26
    large = n.tolist().index(512)
    assert rms[large, column(data, 1.0)] > rms[large, column(data, 0.1)] + 0.15
    assert result.figure.axes[0].get_ylim()[1] == pytest.approx(0.55)  # the book's y range


@pytest.mark.slow  # a step-size sweep: 10-20 s
def test_n_equal_1_is_td_0_in_the_sweeps(made):
    nstep, td_lambda = made("nstep-random-walk").data, made("td-lambda-random-walk").data
    np.testing.assert_array_equal(nstep["alphas"], td_lambda["alphas"])
    np.testing.assert_allclose(nstep["rms"][0], td_lambda["rms"][0], rtol=1e-9)


@pytest.mark.slow  # a step-size sweep: 10-20 s
@pytest.mark.parametrize("name", CHAPTER_12[:3])
def test_intermediate_lambda_beats_td_0(made, name):
    data = made(name).data
    lam, best = data["lam"], np.nanmin(data["rms"], axis=1)
    assert lam.tolist() == [0.0, 0.4, 0.8, 0.9, 0.95, 0.975, 0.99, 1.0]
    assert best[lam.tolist().index(0.8)] < best[0] - 0.05
    assert lam[np.argmin(best)] in (0.4, 0.8, 0.9)
    assert best[-1] > best.min() + 0.1  # lambda = 1 (Monte Carlo) is far from the best


@pytest.mark.slow  # a step-size sweep: 10-20 s
def test_accumulating_traces_diverge_where_true_online_does_not(made):
    accumulating, true_online = made("td-lambda-random-walk"), made("true-online-random-walk")
    a, t = accumulating.data, true_online.data
    high = a["lam"].tolist().index(0.99)
    large = a["alphas"] >= 0.4
    assert np.all(~(a["rms"][high, large] < 1.0))  # diverged: huge, inf or nan, kept as data
    assert np.all(t["rms"][high, large] < 0.75)
    assert not np.all(np.isfinite(a["rms"]))
    # at lambda = 0 the two are the same method; at 0.8 true online TD(lambda) is better
    np.testing.assert_allclose(a["rms"][0], t["rms"][0], rtol=1e-9)
    middle = a["lam"].tolist().index(0.8)
    assert np.nanmin(t["rms"][middle]) < np.nanmin(a["rms"][middle])
    for result in (accumulating, true_online):
        assert result.figure.axes[0].get_ylim()[1] == pytest.approx(0.55)


@pytest.mark.slow  # a step-size sweep: 10-20 s
def test_true_online_td_1_ends_its_episodes_where_monte_carlo_does(made):
    # With lambda = 1 the online lambda-return at the end of an episode (h = T) is the
    # sequence of MC updates from the episode's start: the offline lambda-return.
    true_online, offline = (
        made("true-online-random-walk").data,
        made("lambda-return-random-walk").data,
    )
    np.testing.assert_allclose(true_online["rms"][-1], offline["rms"][-1], rtol=1e-6)


@pytest.mark.slow  # a step-size sweep: 10-20 s
def test_traces_figure_compares_the_three_traces(made):
    data = made("traces-compared").data
    accumulating, replacing, dutch = data["rms"]
    large = data["alphas"] >= 0.5
    assert np.all(replacing[large] < 0.45) and np.all(dutch[large] < 0.45)
    for bounded in (replacing, dutch):  # accumulating is worse (nan: diverged, also worse)
        assert np.all(~(accumulating[large] <= bounded[large] + 0.1))
    assert np.all(~(accumulating[data["alphas"] >= 0.7] < 1.0))  # and diverges at lambda 0.9
    some = large & (data["alphas"] < 1)
    assert np.all(replacing[some] < dutch[some] - 0.005)
    # at alpha = 1 the dutch trace (1 - alpha) z + 1 is the replacing one
    one = column(data, 1.0)
    assert dutch[one] == pytest.approx(replacing[one], rel=1e-12)
    z_acc, z_rep, z_dutch = data["z"]
    assert np.all(z_rep <= z_dutch + 1e-12) and np.all(z_dutch <= z_acc + 1e-12)
    assert z_rep.max() == 1.0 and z_acc.max() > 3.0
    first = data["visits"][0]
    assert np.all(data["z"][:, :first] == 0) and np.all(data["z"][:, first] == 1.0)
