"""Policies as (S, A) probability arrays: uniform, greedy, epsilon-greedy, softmax, sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlbook import policy as pol
from rlbook.mdp import FiniteMDP

# A(0) = {0, 2}, A(1) = {1}, A(2) = {0, 1, 2}, state 3 terminal (every action).
ALLOWED = np.array(
    [
        [True, False, True],
        [False, True, False],
        [True, True, True],
        [False, False, False],
    ]
)


def masked_mdp() -> FiniteMDP:
    P = np.zeros((4, 3, 4))
    P[ALLOWED, 3] = 1.0
    return FiniteMDP.from_arrays(
        P,
        np.zeros((4, 3)),
        gamma=1.0,
        terminal=[False, False, False, True],
        state_labels=["s0", "s1", "s2", "end"],
        action_labels=["a", "b", "c"],
    )


def within(count, n, p, sigmas=5.0) -> bool:
    return abs(count - n * p) <= sigmas * math.sqrt(n * p * (1 - p)) + 1e-9


def test_uniform_respects_allowed():
    pi = pol.uniform(masked_mdp())
    expected = [[0.5, 0.0, 0.5], [0.0, 1.0, 0.0], [1 / 3, 1 / 3, 1 / 3], [1 / 3, 1 / 3, 1 / 3]]
    np.testing.assert_allclose(pi, expected)
    pol.check_policy(masked_mdp(), pi)


def test_greedy_spreads_over_ties():
    Q = np.array([[1.0, 3.0, 3.0], [2.0, 2.0 - 1e-12, 0.0], [5.0, 1.0, 1.0]])
    np.testing.assert_allclose(pol.greedy(Q), [[0, 0.5, 0.5], [0.5, 0.5, 0], [1, 0, 0]])
    # atol decides what a tie is
    np.testing.assert_allclose(pol.greedy(Q, atol=0.0)[1], [1, 0, 0])
    np.testing.assert_allclose(pol.greedy(Q, atol=2.5)[2], [1, 0, 0])
    np.testing.assert_allclose(pol.greedy(Q, atol=4.5)[2], [1 / 3, 1 / 3, 1 / 3])


def test_greedy_with_allowed_and_batch():
    Q = np.array([[1.0, 9.0, 0.0], [0.0, -5.0, 7.0], [2.0, 2.0, 1.0], [0.0, 0.0, 0.0]])
    expected = np.array([[1, 0, 0], [0, 1, 0], [0.5, 0.5, 0], [1 / 3, 1 / 3, 1 / 3]])
    np.testing.assert_allclose(pol.greedy(Q, masked_mdp().allowed), expected)
    batch = pol.greedy(np.stack([Q, -Q]), masked_mdp().allowed)
    assert batch.shape == (2, 4, 3)
    np.testing.assert_allclose(batch[0], expected)
    np.testing.assert_allclose(batch[1, 0], [0, 0, 1])  # -Q: action 2 (0) beats action 0 (-1)


def test_greedy_never_puts_mass_outside_allowed():
    # Allowed values of -inf used to tie with the -inf of the mask.
    Q = np.array([[-np.inf, 5.0, -np.inf]])
    allowed = np.array([[True, False, True]])
    np.testing.assert_allclose(pol.greedy(Q, allowed), [[0.5, 0.0, 0.5]])
    a = pol.greedy_action(np.tile(Q, (200, 1)), allowed, rng=0)
    assert set(a.tolist()) == {0, 2}


def test_greedy_action_breaks_ties_uniformly():
    n = 30_000
    Q = np.tile([1.0, 5.0, 0.0, 5.0, 5.0], (n, 1))
    a = pol.greedy_action(Q, rng=4)
    assert a.shape == (n,)
    counts = np.bincount(a, minlength=5)
    assert counts[[0, 2]].tolist() == [0, 0]
    for action in (1, 3, 4):
        assert within(counts[action], n, 1 / 3), counts
    # with a mask: action 3 is out, so 1 and 4 share
    allowed = np.array([True, True, True, False, True])
    counts = np.bincount(pol.greedy_action(Q, allowed, rng=5), minlength=5)
    assert counts[3] == 0 and counts[[0, 2]].sum() == 0
    assert within(counts[1], n, 0.5), counts
    # the maximiser among allowed actions wins even when a disallowed one is larger
    assert (pol.greedy_action(Q, np.array([True, False, True, False, False]), rng=1) == 0).all()


def test_greedy_action_is_reproducible_and_shaped():
    Q = np.zeros((4, 6, 3))
    a = pol.greedy_action(Q, rng=9)
    assert a.shape == (4, 6)
    np.testing.assert_array_equal(a, pol.greedy_action(Q, rng=np.random.default_rng(9)))
    assert np.ndim(pol.greedy_action(np.array([0.0, 1.0]), rng=0)) == 0
    assert int(pol.greedy_action(np.array([0.0, 1.0]), rng=0)) == 1


def test_epsilon_greedy():
    Q = np.array([[0.0, 1.0, 1.0, 0.0], [3.0, 2.0, 1.0, 0.0]])
    pi = pol.epsilon_greedy(Q, 0.2)
    np.testing.assert_allclose(pi, [[0.05, 0.45, 0.45, 0.05], [0.85, 0.05, 0.05, 0.05]])
    allowed = np.array([[True, True, False, True], [False, True, True, True]])
    pi = pol.epsilon_greedy(Q, 0.3, allowed)
    e = 0.3 / 3
    np.testing.assert_allclose(pi, [[e, e + 0.7, 0, e], [0, e + 0.7, e, e]])
    np.testing.assert_allclose(pol.epsilon_greedy(Q, 0.0), pol.greedy(Q))
    np.testing.assert_allclose(pol.epsilon_greedy(Q, 1.0), 0.25)
    assert pol.epsilon_greedy(np.zeros((5, 2, 4)), 0.1).shape == (5, 2, 4)
    with pytest.raises(ValueError, match=r"epsilon must be in \[0, 1\], got 1\.5"):
        pol.epsilon_greedy(Q, 1.5)
    with pytest.raises(TypeError, match="epsilon must be a real number"):
        pol.epsilon_greedy(Q, None)


def test_softmax():
    H = np.array([[0.0, math.log(2), math.log(4)]])
    np.testing.assert_allclose(pol.softmax(H), [[1 / 7, 2 / 7, 4 / 7]])
    z = 3 + math.sqrt(2)
    np.testing.assert_allclose(pol.softmax(H, tau=2.0), [[1 / z, math.sqrt(2) / z, 2 / z]])
    np.testing.assert_allclose(
        pol.softmax(H, allowed=np.array([[True, True, False]])), [[1 / 3, 2 / 3, 0]]
    )
    np.testing.assert_allclose(pol.softmax(np.array([1000.0, 1000.0])), [0.5, 0.5])  # no overflow
    cold = pol.softmax(np.array([1.0, 2.0]), tau=1e-3)
    np.testing.assert_allclose(cold, [0.0, 1.0], atol=1e-12)
    for tau in (0.0, -1.0):
        with pytest.raises(ValueError, match="tau must be > 0"):
            pol.softmax(H, tau=tau)


def test_sample_frequencies():
    pi = np.array([[0.1, 0.0, 0.6, 0.3], [0.0, 0.0, 0.0, 1.0]])
    n = 50_000
    a = pol.sample(pi, np.zeros(n, int), rng=3)
    counts = np.bincount(a, minlength=4)
    assert counts[1] == 0
    for action in (0, 2, 3):
        assert within(counts[action], n, pi[0, action]), counts
    assert (pol.sample(pi, np.ones(1000, int), rng=3) == 3).all()
    np.testing.assert_array_equal(a, pol.sample(pi, np.zeros(n, int), rng=3))
    assert np.ndim(pol.sample(pi, 1, rng=0)) == 0
    assert pol.sample(pi, np.zeros((3, 2), int), rng=0).shape == (3, 2)


def test_sample_one_policy_per_run():
    # run 0 always takes action 0 in every state, run 1 action 1, run 2 action 2
    pi = np.zeros((3, 2, 3))
    for run in range(3):
        pi[run, :, run] = 1.0
    a = pol.sample(pi, np.array([0, 1, 1]), rng=0)
    assert a.tolist() == [0, 1, 2]
    pi[2, 0] = [0.5, 0.5, 0.0]  # run 2 in state 0 is random, in state 1 it still takes 2
    assert pol.sample(pi, np.array([1, 0, 1]), rng=0)[2] == 2


def test_check_policy():
    mdp = masked_mdp()
    pi = pol.uniform(mdp)
    assert pol.check_policy(mdp, pi.tolist()).shape == (4, 3)
    terminal_free = pi.copy()
    terminal_free[3] = 0.0  # a terminal state needs no action probabilities
    pol.check_policy(mdp, terminal_free)
    with pytest.raises(ValueError, match=r"policy must have shape \(S, A\) = \(4, 3\), got \(4,"):
        pol.check_policy(mdp, pi[:, :2])
    bad = pi.copy()
    bad[2] = [1.5, -0.5, 0.0]
    with pytest.raises(ValueError, match=r"action 'b' in state 's2' is -0\.5, not in"):
        pol.check_policy(mdp, bad)
    bad = pi.copy()
    bad[2, 0] = np.nan
    with pytest.raises(ValueError, match="action 'a' in state 's2' is nan"):
        pol.check_policy(mdp, bad)
    bad = pi.copy()
    bad[0] = [0.5, 0.5, 0.0]
    with pytest.raises(
        ValueError, match=r"action 'b' is not allowed in state 's0' but has probability 0\.5"
    ):
        pol.check_policy(mdp, bad)
    bad = pi.copy()
    bad[2] = [0.5, 0.25, 0.0]
    with pytest.raises(ValueError, match=r"probabilities in state 's2' sum to 0\.75, not 1"):
        pol.check_policy(mdp, bad)
