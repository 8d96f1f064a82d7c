"""The chapter-5 figures, tested on the numbers they plot (quick size, the declared seeds).

The margins were measured over eight seeds at the quick sizes: each assertion holds with
room to spare on all of them, so it does not hang on the declared seed.
"""

import numpy as np
import pytest

import rlbook as rl
from rlbook import figures
from rlbook.figures import ch05_mc as chapter5

NAMES = [
    "mc-blackjack-prediction",
    "mc-blackjack-control",
    "mc-importance-sampling",
    "mc-infinite-variance",
]


def stick_on_20(mdp):
    """Stick on 20 or 21, hit below (naturals stick), written here independently."""
    pi = np.zeros((mdp.n_states, 2))
    for s, label in enumerate(mdp.state_labels):
        hits = isinstance(label, tuple) and len(label) == 3 and label[0] < 20
        pi[s, 1 if hits else 0] = 1.0
    return pi


def panels(mdp, values):
    """(S,) -> (2, 10, 10): usable / no usable ace, sum 12..21, dealer A..10, by labels."""
    out = np.empty((2, 10, 10))
    for usable in (True, False):
        for total in range(12, 22):
            for dealer in range(1, 11):
                s = mdp.state_index((total, dealer, usable))
                out[int(not usable), total - 12, dealer - 1] = values[s]
    return out


def test_the_four_chapter_5_figures_come_after_chapter_4():
    names = figures.names()
    assert [name for name in names if name.startswith("mc-")] == NAMES
    assert names.index("dp-gambler") < names.index(NAMES[0])
    for name in NAMES:
        assert figures.spec(name).section.startswith("Figure 5.")
    assert figures.spec(NAMES[0]).full["episodes"] == (10_000, 500_000)


def test_prediction_figure_shows_figure_5_1():
    mdp = rl.envs.make("blackjack")
    data = figures.make("mc-blackjack-prediction", quick=True).data
    exact = panels(mdp, rl.dp.exact_policy_evaluation(mdp, stick_on_20(mdp)).V)
    np.testing.assert_allclose(data["exact"], exact, atol=1e-12)
    few, many = data["episodes"]
    assert few < many and data["counts"][1].sum() >= many  # one first visit at least per game
    # The many-episode panels: within 5 standard errors (returns in [-1, 1]) of v_pi
    # wherever 100 or more returns were averaged, and within 0.15 where over 1000.
    error = np.abs(data["values"] - exact)
    N = data["counts"][1]
    assert (N >= 100).sum() > 150
    assert np.all(error[1][N >= 100] < 5 / np.sqrt(N[N >= 100]))
    assert error[1][N > 1000].max() < 0.15
    # The few-episode panels are the noisier ones.
    rms = np.sqrt((error**2).mean(axis=(1, 2, 3)))
    assert rms[0] > 2.5 * rms[1]
    # The book's picture: sticking on 20 or 21 mostly wins (unless the dealer shows an ace,
    # v_pi(20, A) = 0.15); lower sums mostly lose.
    assert np.all(data["values"][1, :, 8:, 1:] > 0.3)
    assert data["values"][1, 1, :8].mean() < -0.4


def test_control_figure_shows_figure_5_2():
    mdp = rl.envs.make("blackjack")
    best = rl.dp.value_iteration(mdp)
    hit = mdp.action_labels.index("hit")
    optimal = panels(mdp, (best.Q.argmax(axis=1) == hit).astype(float))
    gap = panels(mdp, np.abs(best.Q[:, 0] - best.Q[:, 1]))
    data = figures.make("mc-blackjack-control", quick=True).data
    np.testing.assert_array_equal(data["optimal"], optimal)
    agree = data["policy"] == optimal
    assert np.all(agree[gap > 0.2])
    clear = gap > 0.05
    assert clear.sum() > 180 and agree[clear].mean() > 0.95
    # Book Figure 5.2, no usable ace (its clear-cut cells): stick on 14..16 against a
    # dealer's 2..6 and always on 18 or more; hit 12 against 7..10.
    assert np.all(data["policy"][1, 2:5, 1:6] == 0) and np.all(data["policy"][1, 6:] == 0)
    assert np.all(data["policy"][1, 0, 6:] == 1)
    # v* is close; MC ES's averages of early, worse, policies' returns lean low.
    V_error = data["V"] - panels(mdp, best.V)
    assert np.abs(V_error).mean() < 0.1 and V_error.mean() < 0


def test_importance_sampling_figure_shows_figure_5_3():
    data = figures.make("mc-importance-sampling", quick=True).data
    assert data["v_true"] == pytest.approx(-0.277204, abs=1e-6)
    ordinary, weighted = data["ordinary"], data["weighted"]
    assert weighted[:100].mean() < 0.7 * ordinary[:100].mean()
    assert ordinary[0] > 2.0  # one lucky episode weighs 2^T
    for mse in (ordinary, weighted):
        assert mse[-100:].mean() < 0.15 * mse[:100].mean()
        assert mse[-1] < 0.03


def test_infinite_variance_figure_shows_figure_5_4():
    data = figures.make("mc-infinite-variance", quick=True).data
    at, ordinary = data["episodes"], data["ordinary"]
    assert at[0] == 1 and at[-1] == figures.spec("mc-infinite-variance").quick["episodes"]
    assert ordinary.shape == (10, at.size) and np.all(ordinary >= 0)
    # Ordinary IS has not settled: every run strays from 1 late on, and the runs disagree.
    late = ordinary[:, at >= 1000]
    assert np.all(np.abs(late - 1.0).max(axis=1) > 0.1)
    assert np.ptp(ordinary[:, -1]) > 0.15
    # Weighted IS: 0 until the first episode that ends with +1, exactly 1 from then on.
    weighted, first = data["weighted"], data["first_one"]
    assert np.all(first >= 1)
    after = np.arange(1, weighted.shape[1] + 1)[None, :] >= first[:, None]
    np.testing.assert_array_equal(weighted, np.where(after, 1.0, 0.0))


def test_stitched_runs_are_ordinary_importance_sampling_across_chunks():
    # With a dense grid, n V_n is the sum of rho G over the first n episodes; each step
    # adds 0 (a right, rho = 0) or 2^T (T lefts ending with +1), across chunk boundaries too.
    data = chapter5.infinite_variance(
        rng=3, runs=3, episodes=70, chunk=7, weighted_episodes=5, points=5000
    ).data
    assert data["episodes"].tolist() == list(range(1, 71))
    sums = data["episodes"] * data["ordinary"]
    steps = np.diff(np.concatenate([np.zeros((3, 1)), sums], axis=1), axis=1)
    hits = steps > 0.5
    assert hits.any()
    np.testing.assert_allclose(steps[~hits], 0.0, atol=1e-9)
    powers = np.log2(steps[hits])
    np.testing.assert_allclose(powers, np.round(powers), atol=1e-9)
    assert np.all(np.round(powers) >= 1)
    with pytest.raises(ValueError, match="multiple of chunk"):
        chapter5.infinite_variance(episodes=75, chunk=7)
