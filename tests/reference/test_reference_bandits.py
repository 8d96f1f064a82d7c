"""rlbook.bandits against the one-run loops of rlbook.reference.bandits.

The gradient bandit draws its random numbers in the same order in both (q*, then per step
the action and the reward), so one seed gives the same run. Epsilon-greedy and UCB draw
theirs differently (the fast version draws every run's exploring action whether it explores
or not), so there the fast version with ``runs=N`` and N reference runs must agree in
distribution: per-run statistics (mean reward and fraction of optimal actions in blocks of
steps, the final squared error of Q over the actions tried) within Z standard errors of
their difference.
"""

import numpy as np
import pytest

import rlbook as rl
from rlbook.reference import bandits as ref

Z = 4.0  # per statistic; about 1e-4 false alarms each, and the seeds are fixed
BLOCKS = 4


def assert_same_mean(fast: np.ndarray, slow: np.ndarray, what: str) -> None:
    """The means over axis 0 (independent runs) agree within Z standard errors.

    If both are samples of one distribution, the variance of the two samples together
    estimates its variance (also for proportions near 0 or 1, where a small sample may
    show none)."""
    fast, slow = np.asarray(fast, dtype=float), np.asarray(slow, dtype=float)
    variance = np.concatenate([fast, slow]).var(axis=0, ddof=1)
    se = np.sqrt(variance * (1 / len(fast) + 1 / len(slow)))
    diff = fast.mean(axis=0) - slow.mean(axis=0)
    z = np.abs(diff) / np.maximum(se, 1e-12)
    assert np.all(z < Z), f"{what}: fast - reference = {diff.round(3)}, z = {z.round(1)}"


def q_error(Q: np.ndarray, q_star: np.ndarray, initial: float) -> np.ndarray:
    """The mean of (Q(a) - q*(a))^2 over the actions tried (whose Q left its initial value),
    per run: the untried actions would only add the noise of q* itself."""
    tried = Q != initial
    return ((Q - q_star) ** 2 * tried).sum(axis=-1) / tried.sum(axis=-1)


def fast_runs(method, problem, runs: int, seed: int, **params) -> tuple:
    """(rewards, optimal) of shape (runs, steps) and the final errors of Q (runs,)."""
    result = method(problem, runs=runs, rng=seed, **params)
    error = q_error(result.estimates, result.q_star, params.get("initial", 0.0))
    return result.rewards, result.optimal, error


def reference_runs(method, problem, runs: int, seed: int, **params) -> tuple:
    """The same from ``runs`` calls of the reference."""
    records = []
    for run_seed in range(1000 * seed, 1000 * seed + runs):
        # the reference draws q* first, so the same seed gives its q* (at t = 1: the final
        # q* only if the problem is stationary)
        q_star = problem.true_values(None, np.random.default_rng(run_seed))
        Q, rewards, optimal = method(problem, rng=run_seed, **params)
        records.append((rewards, optimal, q_error(Q, q_star, params.get("initial", 0.0))))
    return tuple(np.array(x) for x in zip(*records, strict=True))


def statistics(records: tuple, blocks: int, stationary: bool) -> dict:
    """Per run: the mean reward and the fraction of optimal actions in each of ``blocks``
    blocks of steps, and (stationary problems) the final error of Q."""
    rewards, optimal, error = records
    runs, steps = rewards.shape
    per_block = lambda x: x.reshape(runs, blocks, steps // blocks).mean(axis=2)  # noqa: E731
    found = {"reward": per_block(rewards), "optimal": per_block(optimal)}
    if stationary:
        found["error"] = error[:, None]
    return found


def assert_same_distribution(name: str, problem, fast: int, slow: int, blocks: int = BLOCKS,
                             **params) -> None:  # fmt: skip
    """``fast`` runs of rl.bandits.<name> and ``slow`` runs of the reference agree."""
    one = statistics(fast_runs(getattr(rl.bandits, name), problem, fast, 1, **params), blocks,
                     problem.stationary)  # fmt: skip
    other = statistics(reference_runs(getattr(ref, name), problem, slow, 2, **params), blocks,
                       problem.stationary)  # fmt: skip
    for key in one:
        assert_same_mean(one[key], other[key], f"{name} {params}: {key}")


# ---------------------------------------------------------------------- the same numbers
@pytest.mark.parametrize("baseline", [True, False], ids=["baseline", "no-baseline"])
@pytest.mark.parametrize(
    "problem",
    [rl.bandits.make("testbed", mean=4), rl.bandits.make("testbed-nonstationary"),
     rl.bandits.make("binary-b")],
    ids=lambda p: p.name,
)  # fmt: skip
def test_gradient_bandit_same_numbers(problem, baseline):
    for seed in (0, 1):
        H, rewards, optimal = ref.gradient_bandit(
            problem, steps=200, alpha=0.2, baseline=baseline, rng=seed
        )
        fast = rl.bandits.gradient_bandit(
            problem, steps=200, alpha=0.2, baseline=baseline, rng=seed
        )
        np.testing.assert_array_equal(rewards, fast.rewards)
        np.testing.assert_array_equal(optimal, fast.optimal)
        np.testing.assert_allclose(H, fast.estimates, rtol=0, atol=1e-10)


# ---------------------------------------------------------------------- in distribution
TESTBED = rl.bandits.make("testbed")
DRIFTING = rl.bandits.make("testbed-nonstationary", walk_std=0.1)  # q* moves about 1 in 80 steps
SURE = rl.bandits.binary((0.0, 1.0))  # rewards 0 and 1 for sure: R_t = 0 only when exploring


@pytest.mark.parametrize(
    "problem, params",
    [
        (TESTBED, {"epsilon": 0.1}),
        (DRIFTING, {"epsilon": 0.1, "alpha": 0.1}),  # Exercise 2.5, sped up
        (TESTBED, {"epsilon": 0.0, "alpha": 0.1, "initial": 5.0}),  # optimistic (Figure 2.3)
        (SURE, {"epsilon": 0.2}),  # the mean reward is about 1 - epsilon / 2
    ],
    ids=["sample-average", "constant-alpha-nonstationary", "optimistic", "exploration-rate"],
)
def test_epsilon_greedy_in_distribution(problem, params):
    assert_same_distribution("epsilon_greedy", problem, 4000, 150, steps=80, **params)


@pytest.mark.parametrize("problem, c", [(TESTBED, 2.0), (SURE, 1.0)], ids=["testbed", "sure"])
def test_ucb_in_distribution(problem, c):
    """On the sure bandit UCB's choices after the first two are fixed by c sqrt(ln t / N)."""
    blocks = 80 if problem is SURE else BLOCKS  # every step: its reward is (nearly) certain
    assert_same_distribution("ucb", problem, 4000, 150, blocks=blocks, steps=80, c=c)


@pytest.mark.parametrize("name, params", [("epsilon_greedy", {"epsilon": 0.0}),
                                          ("ucb", {"c": 1.0})])  # fmt: skip
def test_ties_are_broken_at_random(name, params):
    """On task B (success probabilities 0.8, 0.9) the greedy method sticks to whichever
    action its ties pick first, and UCB's first two steps are both actions in random order:
    ties to the first action would never pick the optimal one at step 1."""
    problem = rl.bandits.make("binary-b")
    assert_same_distribution(name, problem, 4000, 200, steps=20, **params)
    first = [getattr(ref, name)(problem, steps=1, rng=seed, **params)[2][0] for seed in range(300)]
    assert 0.4 < np.mean(first) < 0.6
