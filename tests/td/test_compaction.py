"""Prediction loops stop stepping finished runs (PredictionLoop.compact): nothing else changes.

Once half of a call's runs have played all their episodes, the loop keeps only the others
(``Episodes.drop_finished``). The runs' values, histories and records must be exactly those
of the runs that played them, whatever slot they had, and the estimates must be what the
method gives without dropping (in distribution: dropping changes which random numbers each
later step draws).
"""

import numpy as np
import pytest

import rlbook as rl
from rlbook.engine import episodes as engine_episodes

WALK = rl.envs.make("random-walk", n=19, rewards=(-1.0, 1.0))
PI = rl.policy.uniform(WALK)
V_TRUE = rl.dp.exact_policy_evaluation(WALK, PI).V

METHODS = {
    "td-lambda": (rl.td.prediction, {"lam": 0.8, "alpha": 0.1}),
    "td-lambda-offline": (rl.td.prediction, {"lam": 0.8, "alpha": 0.1, "offline": True}),
    "n-step": (rl.td.n_step_prediction, {"n": 4, "alpha": 0.1}),
    "n-step-discounted": (rl.td.n_step_prediction, {"n": 4, "alpha": 0.1, "gamma": 0.9}),
    "lambda-return": (rl.td.lambda_return_prediction, {"lam": 0.8, "alpha": 0.1}),
    "true-online": (rl.td.true_online_prediction, {"lam": 0.8, "alpha": 0.1}),
}


@pytest.fixture
def drops(monkeypatch):
    """Count the calls of drop_finished that dropped runs."""
    original = engine_episodes.Episodes.drop_finished
    dropped = []

    def counted(self):
        keep = original(self)
        if keep is not None:
            dropped.append(keep.size)
        return keep

    monkeypatch.setattr(engine_episodes.Episodes, "drop_finished", counted)
    return dropped


@pytest.mark.parametrize("name", METHODS)
def test_dropped_runs_keep_their_values_history_and_records(name, drops):
    method, options = METHODS[name]
    result = method(WALK, PI, episodes=6, runs=300, rng=3, **options)
    assert drops  # runs were dropped, more than once
    assert len(drops) >= 2
    np.testing.assert_array_equal(result.history[:, -1], result.V)  # the last episode's V
    assert np.all(np.isfinite(result.returns)) and np.all(result.lengths > 0)
    assert np.all(np.abs(result.returns) == 1)  # every episode of the walk ends at -1 or +1
    # V changes only at the states a run visited; states never visited keep V = 0
    visited_somewhere = np.any(result.V != 0, axis=1)
    assert visited_somewhere.all()


@pytest.mark.parametrize("name", METHODS)
def test_one_value_per_run_is_still_the_one_value_bit_for_bit(name, drops):
    method, options = METHODS[name]
    scalar = method(WALK, PI, episodes=6, runs=300, rng=5, **options)
    arrays = {k: np.full(300, v) for k, v in options.items() if k in ("alpha", "lam", "n")}
    per_run = method(WALK, PI, episodes=6, runs=300, rng=5, **{**options, **arrays})
    assert drops
    np.testing.assert_array_equal(per_run.history, scalar.history)
    np.testing.assert_array_equal(per_run.returns, scalar.returns)


def test_mixed_values_per_run_follow_their_own_run_after_a_drop(drops):
    # alpha 0 leaves a run's values at 0 whatever slot it ends up in
    alpha = np.tile([0.0001, 0.2], 150)
    result = rl.td.prediction(WALK, PI, episodes=8, runs=300, lam=0.5, alpha=alpha, rng=2)
    assert drops
    small, large = np.abs(result.V[0::2]).max(), np.abs(result.V[1::2]).mean()
    assert small < 0.01 < large


@pytest.mark.parametrize("name", ["td-lambda", "n-step", "lambda-return", "true-online"])
def test_dropping_runs_does_not_change_the_estimates_in_distribution(name, monkeypatch):
    method, options = METHODS[name]
    error = []
    for drop in (True, False):
        if not drop:
            monkeypatch.setattr(engine_episodes.Episodes, "drop_finished", lambda self: None)
        result = method(WALK, PI, episodes=10, runs=2000, rng=11, **options)
        error.append(result.rms_error(V_TRUE)[:, 1:].mean(axis=1))
    with_drop, without = error
    se = np.sqrt(with_drop.var(ddof=1) / with_drop.size + without.var(ddof=1) / without.size)
    assert abs(with_drop.mean() - without.mean()) < 4 * se


# ---------------------------------------------------------------------- control loops
CLIFF = rl.envs.make("cliff-walking")
CONTROL = {
    "sarsa": rl.td.sarsa,
    "q_learning": rl.td.q_learning,
    "expected_sarsa": rl.td.expected_sarsa,
    "n_step_sarsa": rl.td.n_step_sarsa,  # n = 4
}


@pytest.mark.parametrize("name", CONTROL)
def test_control_loops_keep_every_runs_table_and_records_across_drops(name, drops):
    # half the runs learn with a tiny step size: their tables stay at the initial -1, the
    # others' move far from it, whichever slots the runs had when they were dropped
    alpha = np.tile([1e-6, 0.5], 150)
    result = CONTROL[name](CLIFF, episodes=20, alpha=alpha, epsilon=0.1, runs=300, rng=4,
                           initial=-1.0)  # fmt: skip
    assert drops
    assert np.all(np.isfinite(result.returns)) and np.all(result.lengths > 0)
    still = np.abs(result.Q[0::2] + 1.0).max(axis=(1, 2))
    moved = np.abs(result.Q[1::2] + 1.0).max(axis=(1, 2))
    assert still.max() < 0.01 and moved.min() > 1.0


@pytest.mark.parametrize("name", CONTROL)
def test_control_one_value_per_run_is_the_one_value_bit_for_bit_across_drops(name, drops):
    scalar = CONTROL[name](CLIFF, episodes=20, alpha=0.5, epsilon=0.1, runs=200, rng=6)
    per_run = CONTROL[name](
        CLIFF, episodes=20, alpha=np.full(200, 0.5), epsilon=np.full(200, 0.1), runs=200, rng=6
    )
    assert drops
    np.testing.assert_array_equal(per_run.Q, scalar.Q)
    np.testing.assert_array_equal(per_run.returns, scalar.returns)


@pytest.mark.parametrize("name", CONTROL)
def test_control_returns_are_the_same_in_distribution_with_and_without_drops(name, monkeypatch):
    means = []
    for drop in (True, False):
        if not drop:
            monkeypatch.setattr(engine_episodes.Episodes, "drop_finished", lambda self: None)
        result = CONTROL[name](CLIFF, episodes=50, alpha=0.5, epsilon=0.1, runs=1000, rng=9)
        means.append(result.returns.mean(axis=1))
    with_drop, without = means
    se = np.sqrt(with_drop.var(ddof=1) / with_drop.size + without.var(ddof=1) / without.size)
    assert abs(with_drop.mean() - without.mean()) < 4 * se


@pytest.mark.parametrize("name", CONTROL)
def test_a_dropped_runs_table_is_the_table_of_that_run_played_alone(name, drops):
    # greedy (epsilon = 0) on the deterministic cliff from distinct initial values: each run's
    # episodes depend only on its own step size, so every run of the batch must end with the
    # table of the same run played alone, however often the batch dropped finished runs
    Q0 = np.random.default_rng(42).uniform(-1.0, 0.0, (CLIFF.n_states, CLIFF.n_actions))
    alphas = np.tile([0.1, 0.3, 0.5, 0.9], 32)
    options = dict(episodes=30, epsilon=0.0, initial=Q0, max_steps=500)
    batch = CONTROL[name](CLIFF, alpha=alphas, runs=alphas.size, rng=0, **options)
    assert len(drops) >= 1
    for k, alpha in enumerate(alphas[:4]):
        alone = CONTROL[name](CLIFF, alpha=alpha, rng=1, **options)
        for run in range(k, alphas.size, 4):
            np.testing.assert_allclose(batch.Q[run], alone.Q, rtol=0, atol=1e-12)
            np.testing.assert_array_equal(batch.lengths[run], alone.lengths)
