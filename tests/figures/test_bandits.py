"""The chapter-2 figures, tested on the numbers they plot (quick size, the declared seeds).

Each assertion is a claim of the book about its figure, with a margin of three or more
standard deviations at the quick run counts (measured over ten seeds), so that it does not
hang on the declared seed.
"""

import numpy as np
import pytest

from rlbook import figures

NAMES = [
    "bandits-testbed",
    "bandits-epsilon-greedy",
    "bandits-optimistic",
    "bandits-ucb",
    "bandits-gradient",
    "bandits-parameter-study",
    "bandits-softmax",
    "bandits-nonstationary",
    "bandits-binary",
]


def late(curves: np.ndarray, fraction: float = 0.2) -> np.ndarray:
    """The mean of each curve over its last ``fraction`` of steps."""
    steps = curves.shape[-1]
    return curves[..., int(steps * (1 - fraction)) :].mean(axis=-1)


def test_the_nine_chapter_2_figures_are_registered_before_chapter_4():
    names = figures.names()
    assert [name for name in names if name.startswith("bandits-")] == NAMES
    assert names.index("bandits-binary") < names.index("dp-gridworld-5x5")
    for name in NAMES:
        declared = figures.spec(name)
        assert declared.section and declared.quick and declared.full


def test_testbed_figure_shows_n_q_star_1_per_action():
    data = figures.make("bandits-testbed", quick=True).data
    q_star, samples = data["q_star"], data["samples"]
    assert q_star.shape == (10,) and samples.shape[1] == 10
    n = samples.shape[0]
    np.testing.assert_allclose(samples.mean(axis=0), q_star, atol=5 / np.sqrt(n))
    np.testing.assert_allclose(samples.std(axis=0), 1.0, atol=0.15)


def test_epsilon_greedy_figure_shows_figure_2_2():
    data = figures.make("bandits-epsilon-greedy", quick=True).data
    assert data["epsilon"].tolist() == [0.0, 0.01, 0.1]
    reward, optimal = late(data["average_reward"]), late(data["percent_optimal"])
    greedy, small, explore = range(3)
    assert reward[explore] > reward[greedy] + 0.15
    assert optimal[explore] > optimal[small] + 10
    assert optimal[small] > optimal[greedy] + 10
    # Greedy locks on early: its % optimal plateaus at about a third (the book: ~1/3).
    assert 25 < optimal[greedy] < 45
    plateau = data["percent_optimal"][greedy]
    assert abs(plateau[300:600].mean() - plateau[-300:].mean()) < 3


def test_optimistic_figure_shows_figure_2_3():
    data = figures.make("bandits-optimistic", quick=True).data
    optimistic, realistic = data["percent_optimal"]
    assert late(optimistic) > late(realistic) + 5
    # Early on the optimistic method explores: each of the 10 actions once in steps 1..10
    # (10% optimal), while the realistic one already prefers good actions ...
    assert realistic[1:10].mean() > optimistic[1:10].mean() + 5
    assert abs(optimistic[:10].mean() - 10) < 3
    # ... then the spike at step 11 (the best-looking first reward), and a dip after it.
    assert optimistic[10] > optimistic[:10].mean() + 15
    assert optimistic[10] > optimistic[14:40].mean() + 10


def test_ucb_figure_shows_figure_2_4():
    data = figures.make("bandits-ucb", quick=True).data
    ucb, greedy = data["average_reward"]
    assert ucb[20:].mean() > greedy[20:].mean() + 0.02
    assert late(ucb) > late(greedy) + 0.03
    # The spike at step 11: each action has been tried once and UCB takes the one whose
    # single reward was highest; then the bonus of the untried-again actions pulls it away.
    assert ucb[10] > ucb[:10].mean() + 0.5
    assert ucb[10] > ucb[12:20].mean() + 0.1
    optimal = data["percent_optimal"][0]
    assert optimal[10] > optimal[12:20].mean() + 4


def test_gradient_figure_shows_figure_2_5():
    data = figures.make("bandits-gradient", quick=True).data
    optimal = late(data["percent_optimal"])
    for alpha in (0.1, 0.4):
        with_baseline = optimal[(data["alpha"] == alpha) & data["baseline"]][0]
        without = optimal[(data["alpha"] == alpha) & ~data["baseline"]][0]
        assert with_baseline > without + 15, alpha


@pytest.mark.slow  # 25 settings of four methods, 2000 runs each: 8 s
def test_parameter_study_figure_shows_figure_2_6():
    data = figures.make("bandits-parameter-study", quick=True).data
    best = {}
    for name in ("epsilon_greedy", "gradient_bandit", "ucb", "optimistic"):
        curve = data[name]
        assert curve.shape == data[f"{name}_grid"].shape
        peak = int(np.argmax(curve))
        assert 0 < peak < curve.size - 1, (name, curve.round(3))  # an inverted U
        assert curve[peak] > max(curve[0], curve[-1]) + 0.03, name
        best[name] = curve[peak]
    # UCB does best, by a few hundredths. Each setting plays its own problems (no common
    # random numbers), so the quick size is the book's 2000 runs: there this gap and UCB's
    # 0.03 above its ends held on 24 of 24 seeds, but at about two standard errors, not
    # three (the smallest gap seen: 0.002). At 500 runs UCB's 0.03 failed on 3 of 16 seeds.
    assert max(best, key=best.get) == "ucb", best
    assert 1.38 < best["ucb"] < 1.58  # the book: about 1.5


def test_softmax_figure_middle_temperatures_beat_both_extremes():
    data = figures.make("bandits-softmax", quick=True).data
    assert data["tau"].tolist() == [0.01, 0.1, 0.3, 1.0]
    optimal, reward = late(data["percent_optimal"]), late(data["average_reward"])
    # tau = 0.01 is greedy in effect (locks on, about a third optimal); tau = 1 explores so
    # much that it rarely exploits what it knows. Both middle temperatures do better.
    for middle in (1, 2):
        assert optimal[middle] > max(optimal[0], optimal[3]) + 10, middle
        assert reward[middle] > max(reward[0], reward[3]) + 0.1, middle
    assert np.argmax(optimal) == 2 and np.argmax(reward) == 2  # tau = 0.3 is the best
    assert 25 < optimal[0] < 45


@pytest.mark.slow  # 10,000 steps: 7 s
def test_nonstationary_figure_favours_a_constant_step_size():
    data = figures.make("bandits-nonstationary", quick=True).data
    averages, constant = late(data["average_reward"])
    assert constant > averages + 0.05
    averages, constant = late(data["percent_optimal"])
    assert constant > averages + 8


def test_binary_figure_shows_instruction_failing_where_evaluation_learns():
    data = figures.make("bandits-binary", quick=True).data
    methods = data["methods"].tolist()
    assert methods == ["L_R-I", "L_R-P", "supervised", "epsilon-greedy"]
    final = late(data["percent_optimal"])  # (task, method)
    lri, lrp, supervised, values = range(4)
    task_a, task_b = 0, 1
    # Task A (both actions mostly fail): the supervised method labels the other action
    # correct after most plays, keeps switching and stays near 50%; L_R-I learns.
    assert final[task_a, supervised] < 65
    assert final[task_a, supervised] < final[task_a, lri] - 25
    assert final[task_a, lrp] < final[task_a, lri] - 25
    # Task B (both mostly succeed): it sticks with whichever action it labelled first.
    assert final[task_b, supervised] < final[task_b, values] - 15
    assert final[task_a, lri] > 90 and final[task_b, lri] > 65
    assert final[task_a, values] > 80 and final[task_b, values] > 80
