"""The FiniteMDP data model: constructors, canonical outcomes, views, validation, simulator.

Every expected number below is written out by hand from the dynamics of the small MDP, or
computed in the test by a plain Python loop, never read back from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlbook.mdp import FiniteMDP

# ---------------------------------------------------------------------------- a small MDP
# Three states, two actions, state 2 terminal (its rows are written as zeros).
#   (0, a0): s'=0 p=.5 r=1 | s'=1 p=.25 r=2 | s'=2 p=.25 r=3
#   (0, a1): s'=1 p=1 r=-1
#   (1, a0): s'=0 p=.75 r=.5 | s'=2 p=.25 r=10
#   (1, a1): s'=2 p=1 r=4
P_SMALL = np.zeros((3, 2, 3))
P_SMALL[0, 0] = [0.5, 0.25, 0.25]
P_SMALL[0, 1] = [0.0, 1.0, 0.0]
P_SMALL[1, 0] = [0.75, 0.0, 0.25]
P_SMALL[1, 1] = [0.0, 0.0, 1.0]
R3_SMALL = np.zeros((3, 2, 3))
R3_SMALL[0, 0] = [1.0, 2.0, 3.0]
R3_SMALL[0, 1, 1] = -1.0
R3_SMALL[1, 0] = [0.5, 0.0, 10.0]
R3_SMALL[1, 1, 2] = 4.0
TERMINAL_SMALL = [False, False, True]
# r(s, a) by hand: .5*1 + .25*2 + .25*3 = 1.75; -1; .75*.5 + .25*10 = 2.875; 4; 0; 0
R_SMALL = np.array([[1.75, -1.0], [2.875, 4.0], [0.0, 0.0]])
# The canonical outcome arrays, terminal state 2 made a zero-reward self-loop for each action.
INDPTR_SMALL = [0, 3, 4, 6, 7, 8, 9]
NEXT_SMALL = [0, 1, 2, 1, 0, 2, 2, 2, 2]
PROB_SMALL = [0.5, 0.25, 0.25, 1.0, 0.75, 0.25, 1.0, 1.0, 1.0]
REWARD_SMALL = [1.0, 2.0, 3.0, -1.0, 0.5, 10.0, 4.0, 0.0, 0.0]


def small(gamma: float = 0.9, **kw) -> FiniteMDP:
    return FiniteMDP.from_arrays(P_SMALL, R3_SMALL, gamma=gamma, terminal=TERMINAL_SMALL, **kw)


def small_outcomes(**kw) -> FiniteMDP:
    """The same dynamics given shuffled, with a duplicate to merge and a zero to drop."""
    rows = {
        0: [(2, 0.25, 3.0), (0, 0.25, 1.0), (1, 0.0, 99.0), (1, 0.25, 2.0), (0, 0.25, 1.0)],
        1: [(1, 1.0, -1.0)],
        2: [(2, 0.25, 10.0), (0, 0.75, 0.5)],
        3: [(2, 1.0, 4.0)],
        4: [(0, 1.0, 7.0)],  # a terminal row: replaced by the self-loop
        5: [],
    }
    indptr = np.cumsum([0] + [len(rows[i]) for i in range(6)])
    flat = [o for i in range(6) for o in rows[i]]
    ns, p, r = (list(x) for x in zip(*flat, strict=True))
    kw.setdefault("terminal", TERMINAL_SMALL)
    return FiniteMDP.from_outcomes(3, 2, indptr, ns, p, r, gamma=kw.pop("gamma", 0.9), **kw)


def small_table() -> dict:
    return {
        0: {
            0: [(0.5, 0, 1.0, False), (0.25, 1, 2.0, False), (0.25, 2, 3.0, True)],
            1: [(1.0, 1, -1.0, False)],
        },
        1: {0: [(0.75, 0, 0.5, False), (0.25, 2, 10.0, True)], 1: [(1.0, 2, 4.0, True)]},
        2: {0: [(1.0, 2, 0.0, True)], 1: [(1.0, 2, 0.0, True)]},
    }


def binomial_ok(count, n, p, sigmas=5.0) -> bool:
    """``count`` successes out of ``n`` are within ``sigmas`` standard errors of n * p."""
    sd = math.sqrt(n * p * (1 - p))
    return abs(count - n * p) <= sigmas * sd + 1e-9


# ---------------------------------------------------------------------------- constructors
def test_from_arrays_gives_the_canonical_outcomes():
    mdp = small()
    assert (mdp.n_states, mdp.n_actions) == (3, 2)
    assert mdp.indptr.tolist() == INDPTR_SMALL
    assert mdp.next_state.tolist() == NEXT_SMALL
    assert mdp.prob.tolist() == PROB_SMALL
    assert mdp.reward.tolist() == REWARD_SMALL
    assert mdp.terminal.tolist() == TERMINAL_SMALL
    assert mdp.gamma == 0.9


def test_three_constructors_build_the_same_mdp():
    a = small()
    b = small_outcomes()
    c = FiniteMDP.from_transitions(small_table(), gamma=0.9)
    assert a == b
    assert a == c
    assert b.indptr.tolist() == INDPTR_SMALL  # duplicate merged, zero dropped, terminal loop
    assert b.prob.tolist() == PROB_SMALL
    assert c.terminal.tolist() == TERMINAL_SMALL  # found from the done flags


def test_equality_sees_every_difference():
    a = small()
    assert a != a.with_gamma(0.5)
    assert a != a.with_initial([1.0, 0.0, 0.0])
    R3 = R3_SMALL.copy()
    R3[1, 0, 0] = 0.25
    assert a != FiniteMDP.from_arrays(P_SMALL, R3, gamma=0.9, terminal=TERMINAL_SMALL)
    assert a != "not an mdp"
    with pytest.raises(TypeError):
        hash(a)


def test_reward_in_s_a_form_is_the_reward_of_every_outcome():
    Rsa = np.array([[1.0, 2.0], [3.0, 4.0], [0.0, 0.0]])
    mdp = FiniteMDP.from_arrays(P_SMALL, Rsa, gamma=1.0, terminal=TERMINAL_SMALL)
    for i in range(6):
        s, a = divmod(i, 2)
        rewards = mdp.reward[mdp.indptr[i] : mdp.indptr[i + 1]]
        assert rewards.tolist() == [0.0 if s == 2 else Rsa[s, a]] * len(rewards)
    np.testing.assert_allclose(mdp.R, Rsa)


def test_outcomes_are_sorted_merged_and_zero_free():
    # Pair (0, 0) given twice to s'=1 with reward 2 (merged), once to s'=1 with reward -1
    # (kept apart: another reward), once to s'=0, and with a zero-probability outcome.
    mdp = FiniteMDP.from_outcomes(
        2,
        1,
        [0, 5, 6],
        [1, 0, 1, 1, 0, 1],
        [0.25, 0.25, 0.0, 0.25, 0.25, 1.0],
        [2.0, 5.0, 9.0, -1.0, 5.0, 0.0],
        gamma=1.0,
        terminal=[False, True],
    )
    assert mdp.indptr.tolist() == [0, 3, 4]
    assert mdp.next_state.tolist() == [0, 1, 1, 1]
    assert mdp.reward.tolist() == [5.0, -1.0, 2.0, 0.0]
    assert mdp.prob.tolist() == [0.5, 0.25, 0.25, 1.0]
    np.testing.assert_allclose(mdp.R[0, 0], 0.5 * 5 - 0.25 + 0.25 * 2)


def test_dense_and_sparse_views():
    mdp = small()
    expected = P_SMALL.copy()
    expected[2, :, 2] = 1.0  # the terminal self-loop
    np.testing.assert_array_equal(mdp.P, expected)
    np.testing.assert_allclose(mdp.P.sum(axis=2), 1.0)
    assert mdp.P_sparse.shape == (6, 3)
    np.testing.assert_array_equal(mdp.P_sparse.toarray(), expected.reshape(6, 3))
    np.testing.assert_allclose(mdp.R, R_SMALL)


def test_views_agree_with_a_loop_over_outcomes():
    # A random MDP with duplicates, summed by a plain loop in the test.
    rng = np.random.default_rng(3)
    S, A, n = 6, 3, 4
    ns = rng.integers(0, S, S * A * n)
    p = rng.dirichlet(np.ones(n), S * A).ravel()
    r = rng.integers(-2, 3, S * A * n).astype(float)
    mdp = FiniteMDP.from_outcomes(S, A, np.arange(S * A + 1) * n, ns, p, r, gamma=0.5)
    P = np.zeros((S, A, S))
    R = np.zeros((S, A))
    for k in range(S * A * n):
        s, a = divmod(k // n, A)
        P[s, a, ns[k]] += p[k]
        R[s, a] += p[k] * r[k]
    np.testing.assert_allclose(mdp.P, P, atol=1e-12)
    np.testing.assert_allclose(mdp.P_sparse.toarray(), P.reshape(S * A, S), atol=1e-12)
    np.testing.assert_allclose(mdp.R, R, atol=1e-12)
    assert not mdp.deterministic


def test_arrays_are_read_only_and_inputs_untouched():
    terminal = np.array(TERMINAL_SMALL)
    initial = np.array([0.5, 0.5, 0.0])
    mdp = small(initial=initial)
    mdp_terminal_before = terminal.copy()
    for name in ("indptr", "next_state", "prob", "reward", "terminal", "initial", "allowed"):
        array = getattr(mdp, name)
        with pytest.raises(ValueError, match="read-only"):
            array[0] = array[0]
    for view in (mdp.P, mdp.R, mdp.pair, mdp.P_sparse.data, mdp.P_sparse.indices):
        with pytest.raises(ValueError, match="read-only"):
            view.flat[0] = 0
    # The caller's arrays are neither frozen nor changed.
    assert initial.flags.writeable and terminal.flags.writeable
    initial[0] = 1.0
    assert mdp.initial.tolist() == [0.5, 0.5, 0.0]
    np.testing.assert_array_equal(terminal, mdp_terminal_before)
    with pytest.raises(AttributeError):
        mdp.gamma = 0.5


def test_terminal_rows_become_zero_reward_self_loops():
    mdp = small_outcomes()  # row (2, a0) was given as s'=0 with reward 7
    for a in range(2):
        i = 2 * 2 + a
        lo, hi = mdp.indptr[i], mdp.indptr[i + 1]
        assert (mdp.next_state[lo:hi].tolist(), mdp.prob[lo:hi].tolist()) == ([2], [1.0])
        assert mdp.reward[lo:hi].tolist() == [0.0]
    assert mdp.allowed[2].all()
    assert mdp.R[2].tolist() == [0.0, 0.0]


def test_default_initial_is_uniform_over_non_terminal_states():
    assert small().initial.tolist() == [0.5, 0.5, 0.0]


# ---------------------------------------------------------------------------- allowed
def test_allowed_from_empty_rows():
    # State 0 has only action 1; state 1 only action 0; state 2 is terminal.
    P = np.zeros((3, 2, 3))
    P[0, 1, 1] = 1.0
    P[1, 0, 2] = 1.0
    mdp = FiniteMDP.from_arrays(P, np.ones((3, 2)), gamma=1.0, terminal=[False, False, True])
    assert mdp.allowed.tolist() == [[False, True], [True, False], [True, True]]
    assert np.diff(mdp.indptr).tolist() == [0, 1, 1, 0, 1, 1]
    assert mdp.deterministic


def test_explicit_allowed_mask():
    P = P_SMALL.copy()
    P[0, 1] = 0.0  # (0, a1) has no outcomes and is declared outside A(0)
    allowed = np.array([[True, False], [True, True], [False, False]])
    mdp = FiniteMDP.from_arrays(P, R3_SMALL, gamma=1.0, terminal=TERMINAL_SMALL, allowed=allowed)
    assert mdp.allowed.tolist() == [[True, False], [True, True], [True, True]]  # terminal: all
    assert mdp.indptr[2] - mdp.indptr[1] == 0
    assert allowed[2].tolist() == [False, False]  # the caller's mask is not changed


def test_outcomes_outside_allowed_are_rejected():
    allowed = np.array([[True, False], [True, True], [True, True]])
    with pytest.raises(ValueError, match=r"state 0, action '1': is outside A\(s\) but sums to 1"):
        small(allowed=allowed)


def test_allowed_pair_without_outcomes_is_rejected():
    P = P_SMALL.copy()
    P[0, 1] = 0.0
    allowed = np.ones((3, 2), bool)
    with pytest.raises(ValueError, match="state 0, action '1': probabilities sum to 0, not 1"):
        FiniteMDP.from_arrays(P, R3_SMALL, gamma=1.0, terminal=TERMINAL_SMALL, allowed=allowed)


def test_non_terminal_state_without_actions_is_rejected():
    P = P_SMALL.copy()
    P[1] = 0.0
    with pytest.raises(ValueError, match="state 1 is not terminal but has no action"):
        FiniteMDP.from_arrays(P, R3_SMALL, gamma=1.0, terminal=TERMINAL_SMALL)


# ---------------------------------------------------------------------------- validation
def outcomes(**change):
    """Arguments of from_outcomes for a 2-state, 2-action MDP, with some of them changed."""
    args = dict(
        n_states=2,
        n_actions=2,
        indptr=[0, 2, 3, 3, 3],
        next_state=[0, 1, 1],
        prob=[0.5, 0.5, 1.0],
        reward=[1.0, 0.0, 2.0],
        gamma=0.9,
        terminal=[False, True],
    )
    args.update(change)
    return args


def test_valid_base_case():
    mdp = FiniteMDP.from_outcomes(**outcomes())
    assert mdp.allowed.tolist() == [[True, True], [True, True]]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"prob": [-0.5, 1.5, 1.0]}, r"state 0, action '0': probability -0.5 is negative"),
        ({"prob": [0.5, 0.4, 1.0]}, r"state 0, action '0': probabilities sum to 0\.9, not 1"),
        ({"prob": [0.5, 0.5, 1.25]}, r"state 0, action '1': probabilities sum to 1\.25, not 1"),
        ({"prob": [0.5, np.nan, 1.0]}, r"state 0, action '0': probability is nan, not finite"),
        ({"next_state": [0, 2, 1]}, r"state 0, action '0': next state 2 is out of range 0\.\.1"),
        ({"next_state": [0, 1, -1]}, r"state 0, action '1': next state -1 is out of range"),
        ({"next_state": [0, 1.5, 1]}, r"next_state must hold integers"),
        ({"reward": [1.0, np.nan, 2.0]}, r"state 0, action '0': reward is nan, not finite"),
        ({"reward": [1.0, 0.0, np.inf]}, r"state 0, action '1': reward is inf, not finite"),
        ({"reward": [1.0, 0.0, -np.inf]}, r"state 0, action '1': reward is -inf, not finite"),
        ({"indptr": [0, 2, 3, 3]}, r"indptr must have shape \(5,\), got \(4,\)"),
        ({"indptr": [1, 2, 3, 3, 3]}, r"indptr must start at 0 and never decrease"),
        ({"indptr": [0, 3, 2, 3, 3]}, r"indptr must start at 0 and never decrease"),
        ({"next_state": [0, 1]}, r"next_state must have shape \(3,\), got \(2,\)"),
        ({"prob": [0.5, 0.5]}, r"prob must have shape \(3,\), got \(2,\)"),
        ({"reward": [[1.0, 0.0, 2.0]]}, r"reward must have shape \(3,\), got \(1, 3\)"),
        ({"terminal": [False, True, False]}, r"terminal must have shape \(2,\)"),
        ({"terminal": [0, 2]}, r"terminal must hold booleans"),
        ({"n_states": 0}, r"n_states must be a positive integer, got 0"),
        ({"n_actions": 2.0}, r"n_actions must be a positive integer, got 2\.0"),
        ({"state_labels": ["a"]}, r"state_labels has 1 labels for 2 states"),
        ({"state_labels": ["a", "a"]}, r"state_labels must be distinct, but 'a' appears twice"),
        ({"action_labels": ["x", "y", "z"]}, r"action_labels has 3 labels for 2 actions"),
        ({"action_labels": ["x", "x"]}, r"action_labels must be distinct, but 'x' appears"),
        ({"reward_std": [1.0, -1.0, 0.0]}, r"state 0, action '0': reward_std -1 is not >= 0"),
        ({"reward_std": [1.0, 1.0]}, r"reward_std must have shape \(3,\)"),
        ({"initial": [1.5, -0.5]}, r"initial: probability of state 1 is -0.5, not in \[0, 1\]"),
        ({"initial": [0.5, 0.25]}, r"initial probabilities sum to 0\.75, not 1"),
        ({"initial": [1.0]}, r"initial must have shape \(2,\), got \(1,\)"),
        ({"initial": [np.nan, 1.0]}, r"initial: probability of state 0 is nan"),
        ({"terminal": [True, True]}, r"every state is terminal"),
        ({"terminal": [True, True], "initial": [1.0, 0.0]}, r"every state is terminal"),
        ({"gamma": -0.1}, r"gamma must be in \[0, 1\], got -0\.1"),
        ({"gamma": 1.5}, r"gamma must be in \[0, 1\], got 1\.5"),
        ({"gamma": np.nan}, r"gamma must be finite, got nan"),
    ],
)
def test_from_outcomes_rejects(change, message):
    with pytest.raises(ValueError, match=message):
        FiniteMDP.from_outcomes(**outcomes(**change))


def test_labels_name_the_state_and_action_at_fault():
    with pytest.raises(ValueError, match=r"state 'top', action 'right': probabilities sum to 0\.9"):
        FiniteMDP.from_outcomes(
            **outcomes(
                prob=[0.5, 0.5, 0.9], state_labels=["top", "end"], action_labels=["left", "right"]
            )
        )


@pytest.mark.parametrize("gamma", ["0.9", None, True, [0.9]])
def test_gamma_must_be_a_number(gamma):
    with pytest.raises(TypeError, match="gamma must be a real number"):
        FiniteMDP.from_outcomes(**outcomes(gamma=gamma))


@pytest.mark.parametrize("gamma", [0, 0.0, 1, 1.0, np.float64(0.5)])
def test_gamma_bounds_are_included(gamma):
    assert FiniteMDP.from_outcomes(**outcomes(gamma=gamma)).gamma == float(gamma)


@pytest.mark.parametrize(
    ("P", "R", "message"),
    [
        (np.ones((3, 2)), np.zeros((3, 2)), r"P must have shape \(S, A, S\), got \(3, 2\)"),
        (np.ones((3, 2, 4)), np.zeros((3, 2)), r"P must have shape \(S, A, S\), got \(3, 2, 4\)"),
        (P_SMALL, np.zeros((3, 3)), r"R must have shape \(S, A\) = \(3, 2\) or \(S, A, S\)"),
        (P_SMALL, np.zeros((3, 2, 2)), r"R must have shape"),
    ],
)
def test_from_arrays_rejects_shapes(P, R, message):
    with pytest.raises(ValueError, match=message):
        FiniteMDP.from_arrays(P, R, gamma=0.9, terminal=TERMINAL_SMALL)


def test_from_arrays_rejects_bad_numbers():
    P = P_SMALL.copy()
    P[1, 1] = [0.0, 0.5, 0.25]
    with pytest.raises(ValueError, match=r"state 1, action '1': probabilities sum to 0\.75"):
        FiniteMDP.from_arrays(P, R3_SMALL, gamma=0.9, terminal=TERMINAL_SMALL)
    P = P_SMALL.copy()
    P[0, 1] = [-0.5, 1.5, 0.0]
    with pytest.raises(ValueError, match=r"state 0, action '1': probability -0\.5 is negative"):
        FiniteMDP.from_arrays(P, R3_SMALL, gamma=0.9, terminal=TERMINAL_SMALL)
    # A NaN reward is refused even where P is zero (it must not be silently dropped).
    R3 = R3_SMALL.copy()
    R3[0, 1, 2] = np.nan
    with pytest.raises(ValueError, match=r"state 0, action '1': reward is nan, not finite"):
        FiniteMDP.from_arrays(P_SMALL, R3, gamma=0.9, terminal=TERMINAL_SMALL)
    with pytest.raises(ValueError, match=r"state 1, action '0': reward is inf"):
        FiniteMDP.from_arrays(
            P_SMALL, [[0, 0], [np.inf, 0], [0, 0]], gamma=0.9, terminal=TERMINAL_SMALL
        )


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({0: {0: [(1.0, 1, 0.0)]}, 1: {0: [(1.0, 1, 0.0, True)]}}, r"must be \(p, s', r, done\)"),
        ({0: {0: [(1.0, 3, 0.0, True)]}, 1: {0: []}}, r"next states must be integers in 0\.\.1"),
        ({0: {0: [(1.0, 1, 0.0, True)]}, 2: {0: []}}, r"the table's states must be 0\.\.1"),
        ({0: {0: [(0.5, 1, 0.0, True)]}, 1: {0: []}}, r"state 0, action '0': probabilities sum"),
        (
            {
                0: {0: [(0.5, 1, 0.0, True), (0.5, 2, 0.0, False)]},
                1: {0: []},
                2: {0: [(1.0, 1, 0.0, False)]},
            },
            r"inconsistent table: state 1 is entered with done=True elsewhere but with "
            r"done=False from state 2, action 0",
        ),
    ],
)
def test_from_transitions_rejects(table, message):
    with pytest.raises(ValueError, match=message):
        FiniteMDP.from_transitions(table, gamma=1.0)


def test_from_transitions_actions_out_of_range():
    with pytest.raises(ValueError, match=r"state 0: actions must be in 0\.\.0, got \[0, 1\]"):
        FiniteMDP.from_transitions(
            {0: {0: [(1.0, 1, 0.0, True)], 1: []}, 1: {0: []}}, gamma=1.0, n_actions=1
        )
    with pytest.raises(TypeError, match="expected a mapping"):
        FiniteMDP.from_transitions([[(1.0, 0, 0.0, True)]], gamma=1.0)


def test_from_transitions_fills_missing_actions_as_not_allowed():
    table = {0: {1: [(1.0, 1, 5.0, True)]}, 1: {}}
    mdp = FiniteMDP.from_transitions(table, gamma=1.0, n_actions=3)
    assert mdp.allowed.tolist() == [[False, True, False], [True, True, True]]
    assert mdp.R[0, 1] == 5.0
    assert mdp.terminal.tolist() == [False, True]


def test_from_transitions_holds_only_reachable_states_to_consistency():
    # State 2 enters terminal state 1 with done=False, but no episode from state 0 reaches 2.
    table = {0: {0: [(1.0, 1, 1.0, True)]}, 1: {0: []}, 2: {0: [(1.0, 1, 0.0, False)]}}
    mdp = FiniteMDP.from_transitions(table, gamma=1.0, initial=[1.0, 0.0, 0.0])
    assert mdp.terminal.tolist() == [False, True, False]
    with pytest.raises(ValueError, match="inconsistent table"):
        FiniteMDP.from_transitions(table, gamma=1.0, initial=[0.5, 0.0, 0.5])
    with pytest.raises(ValueError, match=r"initial must have shape \(3,\)"):
        FiniteMDP.from_transitions(table, gamma=1.0, initial=[0.0, 0.0, 0.0, 1.0])


# ---------------------------------------------------------------------------- large MDPs
def test_large_mdp_uses_no_dense_array():
    S, A, n = 100_000, 4, 5
    rng = np.random.default_rng(0)
    ns = rng.integers(0, S, S * A * n)
    p = np.tile([0.5, 0.25, 0.125, 0.0625, 0.0625], S * A)
    r = np.tile([1.0, 2.0, 3.0, 4.0, 5.0], S * A)
    mdp = FiniteMDP.from_outcomes(S, A, np.arange(S * A + 1) * n, ns, p, r, gamma=0.9)
    # r(s, a) = .5 + .5 + .375 + .25 + .3125 whatever the next states are
    np.testing.assert_allclose(mdp.R, 1.9375)
    assert mdp.P_sparse.shape == (S * A, S)
    np.testing.assert_allclose(mdp.P_sparse.sum(axis=1), 1.0)
    s = mdp.reset(rng, size=1000)
    s_next, reward, terminated = mdp.step(s, rng.integers(0, A, 1000), rng)
    assert s_next.shape == reward.shape == terminated.shape == (1000,)
    assert np.isin(reward, [1.0, 2.0, 3.0, 4.0, 5.0]).all()
    assert "P" not in mdp.__dict__
    with pytest.raises(ValueError, match=r"dense view P would have .* entries.*use P_sparse"):
        _ = mdp.P
    assert "P" not in mdp.__dict__


# ---------------------------------------------------------------------------- simulator
def test_reset_follows_initial():
    initial = np.array([0.2, 0.0, 0.5, 0.3, 0.0])
    P = np.zeros((5, 1, 5))
    P[:, 0, 0] = 1.0
    mdp = FiniteMDP.from_arrays(P, np.zeros((5, 1)), gamma=1.0, initial=initial)
    n = 100_000
    s = mdp.reset(np.random.default_rng(1), size=n)
    assert s.shape == (n,) and np.issubdtype(s.dtype, np.integer)
    counts = np.bincount(s, minlength=5)
    for state in range(5):
        assert binomial_ok(counts[state], n, initial[state]), (state, counts)
    assert np.ndim(mdp.reset(0)) == 0
    assert mdp.reset(0, size=(2, 3)).shape == (2, 3)


class _EdgeGenerator(np.random.Generator):
    """A Generator whose ``random`` always returns its largest value, 1 - 2**-53."""

    def random(self, size=None, dtype=np.float64, out=None):
        return np.full(() if size is None else size, 1.0 - 2.0**-53)[()]


def test_reset_never_draws_a_state_of_probability_zero():
    # cumsum of ten 0.1 is 0.9999999999999999 while their sum is 1.0: an edge-of-1 draw
    # used to fall past the last state of positive probability.
    initial = np.r_[np.full(10, 0.1), 0.0, 0.0]
    P = np.zeros((12, 1, 12))
    P[:, 0, 0] = 1.0
    mdp = FiniteMDP.from_arrays(P, np.zeros((12, 1)), gamma=1.0, initial=initial)
    assert mdp.reset(_EdgeGenerator(np.random.PCG64(0)), size=3).tolist() == [9, 9, 9]


def test_step_stays_in_the_row_of_its_pair_at_the_edge_of_one():
    # With 2**19 pairs, pair + u rounds up to pair + 1 when u = 1 - 2**-53.
    S, A = 2**18, 2
    mdp = FiniteMDP.from_outcomes(
        S,
        A,
        np.arange(S * A + 1) * 2,
        np.tile([0, 1], S * A),
        np.full(2 * S * A, 0.5),
        np.tile([0.0, 1.0], S * A),
        gamma=1.0,
    )
    s_next, r, _ = mdp.step(np.array([S - 1, 1000, 0]), 1, _EdgeGenerator(np.random.PCG64(0)))
    assert s_next.tolist() == [1, 1, 1]  # the last outcome of each pair
    assert r.tolist() == [1.0, 1.0, 1.0]


def test_step_frequencies_match_prob():
    mdp = small()
    n = 200_000
    rng = np.random.default_rng(7)
    for s, a, expected in [
        (0, 0, {(0, 1.0): 0.5, (1, 2.0): 0.25, (2, 3.0): 0.25}),
        (1, 0, {(0, 0.5): 0.75, (2, 10.0): 0.25}),
    ]:
        s_next, r, terminated = mdp.step(np.full(n, s), np.full(n, a), rng)
        pairs = list(zip(s_next.tolist(), r.tolist(), strict=True))
        assert set(pairs) == set(expected)
        for outcome, p in expected.items():
            assert binomial_ok(pairs.count(outcome), n, p), (s, a, outcome)
        np.testing.assert_array_equal(terminated, s_next == 2)


def test_step_on_a_batch_of_pairs():
    mdp = small()
    s = np.array([0, 0, 1, 1, 2, 2] * 2000)
    a = np.array([0, 1, 0, 1, 0, 1] * 2000)
    s_next, r, terminated = mdp.step(s, a, 11)
    np.testing.assert_array_equal(terminated, np.array(TERMINAL_SMALL)[s_next])
    # deterministic pairs
    assert (s_next[a + 2 * s == 1] == 1).all() and (r[a + 2 * s == 1] == -1).all()
    assert (s_next[(s == 1) & (a == 1)] == 2).all() and (r[(s == 1) & (a == 1)] == 4).all()
    # terminal self-loops with zero reward
    assert (s_next[s == 2] == 2).all() and (r[s == 2] == 0).all() and terminated[s == 2].all()


def test_step_rejects_bad_input():
    P = P_SMALL.copy()
    P[0, 1] = 0.0
    mdp = FiniteMDP.from_arrays(
        P,
        R3_SMALL,
        gamma=1.0,
        terminal=TERMINAL_SMALL,
        state_labels=["a", "b", "end"],
        action_labels=["L", "R"],
    )
    with pytest.raises(ValueError, match="action 'R' is not allowed in state 'a'"):
        mdp.step(np.array([1, 0]), np.array([1, 1]))
    with pytest.raises(ValueError, match=r"state 3 is out of range 0\.\.2"):
        mdp.step(3, 0)
    with pytest.raises(ValueError, match=r"state -1 is out of range"):
        mdp.step(np.array([0, -1]), 0)
    with pytest.raises(ValueError, match=r"action 2 is out of range 0\.\.1"):
        mdp.step(1, np.array([0, 2]))
    with pytest.raises(TypeError, match="must be integers"):
        mdp.step(np.array([0.0]), 0)
    with pytest.raises(TypeError, match="must be integers"):
        mdp.step(0, np.array([True]))
    with pytest.raises(ValueError):
        mdp.step(np.zeros(2, int), np.zeros(3, int))  # shapes do not broadcast


def test_step_broadcasts_and_keeps_scalars_scalar():
    mdp = small()
    out = mdp.step(np.array([[0], [1]]), np.array([0, 1, 1]), 0)
    assert [x.shape for x in out] == [(2, 3)] * 3
    out = mdp.step(1, np.array([1, 1]), 0)
    assert [x.shape for x in out] == [(2,)] * 3
    assert out[0].tolist() == [2, 2] and out[1].tolist() == [4.0, 4.0]
    s_next, r, terminated = mdp.step(1, 1, 0)
    assert np.shape(s_next) == np.shape(r) == np.shape(terminated) == ()
    assert (int(s_next), float(r), bool(terminated)) == (2, 4.0, True)
    assert mdp.step(np.array([], int), np.array([], int))[0].shape == (0,)


def rollout(mdp, rng, runs=64, steps=40):
    rng = np.random.default_rng(rng) if not isinstance(rng, np.random.Generator) else rng
    s = mdp.reset(rng, size=runs)
    states, rewards = [s], []
    for _ in range(steps):
        s, r, terminated = mdp.step(s, rng.integers(0, 2, runs), rng)
        s = np.where(terminated, mdp.reset(rng, size=runs), s)
        states.append(s)
        rewards.append(r)
    return np.array(states), np.array(rewards)


def test_same_seed_same_trajectories():
    mdp = small()
    a = rollout(mdp, 5)
    b = rollout(mdp, np.random.default_rng(5))
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1].tobytes() == b[1].tobytes()
    c = rollout(mdp, 6)
    assert not np.array_equal(a[0], c[0])
    s1 = mdp.step(np.zeros(100, int), 0, rng=3)
    s2 = mdp.step(np.zeros(100, int), 0, rng=3)
    np.testing.assert_array_equal(s1[0], s2[0])


def test_reward_noise_has_the_right_mean_and_std():
    # (0, a0): s'=1 with mean reward -0.1 and std 1 (Example 6.7); (0, a1): s'=1, reward 2, no noise
    mdp = FiniteMDP.from_outcomes(
        2,
        2,
        [0, 1, 2, 3, 4],
        [1, 1, 1, 1],
        [1.0, 1.0, 1.0, 1.0],
        [-0.1, 2.0, 0.0, 0.0],
        gamma=1.0,
        terminal=[False, True],
        reward_std=[1.0, 0.0, 0.0, 0.0],
    )
    assert mdp.R[0].tolist() == [-0.1, 2.0]  # DP sees the mean
    assert mdp.reward_std is not None
    n = 100_000
    _, r, _ = mdp.step(np.zeros(n, int), 0, 2)
    assert abs(r.mean() - (-0.1)) < 5 / math.sqrt(n)
    # The sample std of n normals has a standard error of about 1 / sqrt(2 n).
    assert abs(r.std() - 1.0) < 5 / math.sqrt(2 * n)
    _, r, _ = mdp.step(np.zeros(1000, int), 1, 2)
    assert (r == 2.0).all()
    _, r, _ = mdp.step(np.ones(1000, int), 0, 2)
    assert (r == 0.0).all()  # terminal self-loops are noise free
    # All-zero reward_std is the same as none.
    quiet = FiniteMDP.from_outcomes(
        2,
        1,
        [0, 1, 2],
        [1, 1],
        [1.0, 1.0],
        [1.0, 0.0],
        gamma=1.0,
        terminal=[False, True],
        reward_std=[0.0, 0.0],
    )
    assert quiet.reward_std is None


def chain(S=6):
    """A deterministic chain: action 0 left, action 1 right, reward = index of the target."""
    P = np.zeros((S, 2, S))
    R = np.zeros((S, 2, S))
    for s in range(S):
        for a, t in enumerate((max(s - 1, 0), min(s + 1, S - 1))):
            P[s, a, t] = 1.0
            R[s, a, t] = float(t)
    terminal = np.zeros(S, bool)
    terminal[-1] = True
    return FiniteMDP.from_arrays(P, R, gamma=1.0, terminal=terminal)


def test_deterministic_fast_path_matches_the_general_path():
    mdp = chain()
    assert mdp.deterministic
    general = chain()
    general.__dict__["deterministic"] = False  # force the searchsorted path
    s = np.repeat(np.arange(6), 2)
    a = np.tile([0, 1], 6)
    fast = mdp.step(s, a, 0)
    slow = general.step(s, a, 0)
    for x, y in zip(fast, slow, strict=True):
        np.testing.assert_array_equal(x, y)
    # and both agree with the chain as written down
    expected = [0, 1, 0, 2, 1, 3, 2, 4, 3, 5, 5, 5]
    assert fast[0].tolist() == expected
    sources = s.tolist()
    assert fast[1].tolist() == [
        float(t) if s0 < 5 else 0.0 for t, s0 in zip(expected, sources, strict=True)
    ]
    assert fast[2].tolist() == [t == 5 for t in expected]
    assert not small().deterministic


# ---------------------------------------------------------------------------- derived MDPs
def labelled():
    cells = np.array([[0, 0], [0, 1], [1, 1]])
    return small(
        state_labels=[(0, 0), (0, 1), (1, 1)],
        action_labels=["left", "right"],
        grid_shape=(2, 2),
        grid_cells=cells,
        name="tiny",
    )


def test_with_gamma():
    mdp = small()
    other = mdp.with_gamma(0.5)
    assert (other.gamma, mdp.gamma) == (0.5, 0.9)
    assert other == small(gamma=0.5)
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\], got 2"):
        mdp.with_gamma(2)
    with pytest.raises(TypeError, match="gamma must be a real number"):
        mdp.with_gamma("0.5")


def test_with_initial():
    mdp = labelled()
    assert mdp.with_initial((0, 1)).initial.tolist() == [0.0, 1.0, 0.0]
    assert mdp.with_initial([0.25, 0.75, 0.0]).initial.tolist() == [0.25, 0.75, 0.0]
    assert mdp.with_initial(np.array([1.0, 0.0, 0.0])).initial.tolist() == [1.0, 0.0, 0.0]
    assert mdp.initial.tolist() == [0.5, 0.5, 0.0]  # unchanged
    assert mdp.with_initial((0, 1)).reset(0, size=50).tolist() == [1] * 50
    assert small().with_initial(1).initial.tolist() == [0.0, 1.0, 0.0]
    with pytest.raises(ValueError, match=r"unknown state \(1, 0\) \(did you mean"):
        mdp.with_initial((1, 0))
    with pytest.raises(ValueError, match="unknown state 'start'"):
        mdp.with_initial("start")
    with pytest.raises(ValueError, match=r"state 7 is out of range 0\.\.2"):
        small().with_initial(7)
    with pytest.raises(ValueError, match=r"initial probabilities sum to 0\.5"):
        mdp.with_initial([0.25, 0.25, 0.0])
    with pytest.raises(ValueError, match=r"probability of state .* is -0\.5"):
        mdp.with_initial(np.array([1.5, -0.5, 0.0]))
    with pytest.raises(ValueError, match=r"initial must have shape \(3,\)"):
        mdp.with_initial([0.5, 0.5])


def test_state_index():
    mdp = labelled()
    assert [mdp.state_index(label) for label in [(0, 0), (0, 1), (1, 1)]] == [0, 1, 2]
    assert mdp.state_index((np.int64(1), np.int64(1))) == 2
    with pytest.raises(ValueError, match=r"unknown state \(1, 2\) \(did you mean '\(1, 1\)'\?\)"):
        mdp.state_index((1, 2))
    with pytest.raises(ValueError, match="unknown state"):
        mdp.state_index([0, 0])  # unhashable
    assert small().state_index(2) == 2
    with pytest.raises(ValueError, match=r"state 3 is out of range 0\.\.2"):
        small().state_index(3)


def test_to_grid():
    mdp = labelled()
    grid = mdp.to_grid(np.array([1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(grid, [[1.0, 2.0], [np.nan, 3.0]])
    batch = mdp.to_grid(np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]))
    assert batch.shape == (2, 2, 2)
    np.testing.assert_array_equal(batch[1], [[4.0, 5.0], [np.nan, 6.0]])
    with pytest.raises(ValueError, match=r"last axis of 3 states, got shape \(4,\)"):
        mdp.to_grid(np.zeros(4))
    with pytest.raises(ValueError, match="is not a grid world"):
        small().to_grid(np.zeros(3))


def test_grid_cells_outside_the_grid_are_rejected():
    with pytest.raises(ValueError, match=r"grid_cells: state 2 is at \(2, 0\), outside the 2 x 2"):
        small(grid_shape=(2, 2), grid_cells=[[0, 0], [0, 1], [2, 0]])
    with pytest.raises(ValueError, match=r"grid_cells must have shape \(3, 2\)"):
        small(grid_shape=(2, 2), grid_cells=[[0, 0], [0, 1]])
    hidden = small(grid_shape=(1, 2), grid_cells=[[0, 0], [0, 1], [-1, -1]])
    np.testing.assert_array_equal(hidden.to_grid(np.array([7.0, 8.0, 9.0])), [[7.0, 8.0]])


def test_repr():
    assert repr(labelled()) == (
        "FiniteMDP('tiny': 3 states (1 terminal), 2 actions, 9 outcomes, gamma=0.9)"
    )
    assert repr(small(gamma=1.0)).endswith("gamma=1)")


def test_rng_argument():
    mdp = small()
    gen = np.random.default_rng(0)
    assert mdp.reset(gen, size=3).shape == (3,)
    seq = mdp.reset(np.random.SeedSequence(4), size=20)
    np.testing.assert_array_equal(seq, mdp.reset(np.random.SeedSequence(4), size=20))
    with pytest.raises(ValueError, match="a seed must be a non-negative integer, got -1"):
        mdp.reset(-1)
    with pytest.raises(TypeError, match=r"rng: expected None, an int seed or a numpy\.random"):
        mdp.step(0, 0, rng="seed")
    with pytest.raises(TypeError, match="rng: expected"):
        mdp.reset(np.random.RandomState(0))  # the legacy global-style generator is refused
