"""The chapter-6 control figures and Example 12.1, tested on the numbers they plot (quick size).

Each assertion is a claim of the book about its figure, with a margin of several standard
errors at the quick run counts (checked over several seeds), so that it does not hang on the
declared seed.
"""

import numpy as np
import pytest

from rlbook import figures
from rlbook.figures import ch06_control as control

NAMES = [
    "td-windy-gridworld",
    "td-cliff-walking",
    "td-interim-asymptotic",
    "td-maximization-bias",
    "sarsa-lambda-traces",
]


@pytest.fixture(scope="module")
def quick():
    """Each figure's data at the quick size, made once for the module."""
    return {name: figures.make(name, quick=True).data for name in NAMES}


def test_the_control_figures_are_registered_after_the_earlier_chapters():
    names = figures.names()
    assert [name for name in names if name in NAMES] == NAMES
    assert names.index("dp-gambler") < names.index(NAMES[0])
    for name in NAMES:
        declared = figures.spec(name)
        assert declared.section and declared.quick and declared.full


@pytest.mark.slow  # the module's figures: about a minute
def test_windy_gridworld_learns_shorter_episodes_near_the_optimum(quick):
    data = quick["td-windy-gridworld"]
    lengths, steps = data["lengths"], data["cumulative_steps"]
    assert np.all(np.diff(steps, axis=1) > 0)
    assert 6500 < steps[0, -1] < 10_000  # the book: 170 episodes in about 8000 steps
    # The slope increases: the last episodes are far shorter than the first ones, and near
    # the 15-step optimum (epsilon-greedy exploration keeps them a few steps longer).
    assert lengths[0, :10].mean() > 5 * lengths[0, -10:].mean()
    assert 15 <= lengths[0, -10:].mean() < 30
    assert 7 <= lengths[1, -10:].mean() < lengths[0, -10:].mean()  # king's moves: 7 at best
    assert steps[1, -1] < steps[0, -1]
    # A greedy path never beats the optimum, and some runs' greedy paths reach it.
    for paths, best in zip(data["path_lengths"], (15, 7), strict=True):
        reached = paths[paths > 0]
        assert reached.size and reached.min() == best
    assert len(data["path"]) - 1 >= 15 and len(data["king_path"]) - 1 >= 7


@pytest.mark.slow  # the module's figures: about a minute
def test_cliff_walking_sarsa_walks_safe_and_q_learning_the_edge(quick):
    data = quick["td-cliff-walking"]
    sarsa, q = data["returns"][:, -100:].mean(axis=1)
    assert sarsa > q + 10  # the book: about -25 against -50
    sarsa_paths, q_paths = data["path_lengths"]
    assert np.mean(q_paths == 13) > 0.9  # the optimal path along the cliff
    assert np.all(sarsa_paths[sarsa_paths > 0] > 13)
    q_path, sarsa_path = data["q_path"], data["sarsa_path"]
    assert len(q_path) == 14 and np.all(q_path[1:-1, 0] == 2)  # one row above the cliff
    middle = (sarsa_path[:, 1] >= 1) & (sarsa_path[:, 1] <= 10)
    assert len(sarsa_path) > 14 and np.all(sarsa_path[middle, 0] <= 1)  # the safer path


@pytest.mark.slow  # the module's figures: about a minute
def test_interim_and_asymptotic_performance_order_the_methods_as_figure_6_3(quick):
    data = quick["td-interim-asymptotic"]
    sarsa, expected, q = data["interim"]
    one = list(data["alphas"]).index(1.0)
    assert expected[one] > sarsa[one] + 10
    assert np.all(q < expected - 5)
    asymptotic = data["asymptotic"]
    assert np.all(asymptotic[1] > asymptotic[2] + 10)  # Expected Sarsa about -20, Q about -50
    assert asymptotic[1, one] > asymptotic[0, one] + 10  # Sarsa falls off at large alpha


@pytest.mark.slow  # the module's figures: about a minute
def test_maximization_bias_q_learning_goes_left_double_q_does_not(quick):
    q, double = quick["td-maximization-bias"]["percent_left"]
    assert q[:20].max() > 50  # well above the 5% of the optimal epsilon-greedy policy
    assert double[:100].mean() < q[:100].mean() - 30
    assert 4 < double[-50:].mean() < 10  # near 5% at the end
    assert q[-50:].mean() > double[-50:].mean() + 2


def increased(dQ: np.ndarray) -> set[tuple[int, int]]:
    """The (state, action) pairs whose value an episode increased."""
    s, a = np.nonzero(dQ > 0)
    return set(zip(s.tolist(), a.tolist(), strict=True))


@pytest.mark.parametrize("seed", [25, 3])
def test_traces_one_step_n_step_and_sarsa_lambda_increments(seed):
    declared = figures.spec("sarsa-lambda-traces")
    data = control.sarsa_lambda_traces(rng=seed, **declared.quick).data
    n, lam, alpha = declared.quick["n"], declared.quick["lam"], 0.5
    states, actions = data["states"], data["actions"]
    one, n_step, traced = data["increments"]
    T = len(states)
    assert data["same_path"] and T > 1
    assert increased(one) == {(states[-1], actions[-1])} and one[states[-1], actions[-1]] == alpha
    assert np.all(n_step >= 0) and np.all(traced >= 0)
    last_n = set(zip(states[-n:].tolist(), actions[-n:].tolist(), strict=True))
    assert increased(n_step) == last_n
    # Sarsa(lambda), replacing traces, gamma = 1: every pair of the path, by
    # alpha lambda^k for the pair last visited k steps before the end.
    last = {pair: t for t, pair in enumerate(zip(states.tolist(), actions.tolist(), strict=True))}
    assert increased(traced) == set(last)
    order = sorted(last, key=last.get)
    values = np.array([traced[pair] for pair in order])
    assert np.all(np.diff(values) > 0)  # decreasing back along the path
    expected = alpha * lam ** (T - 1 - np.array([last[pair] for pair in order]))
    np.testing.assert_allclose(values, expected, rtol=1e-9)
