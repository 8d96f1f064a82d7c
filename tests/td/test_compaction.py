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
