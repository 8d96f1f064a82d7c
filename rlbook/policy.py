"""Policies as (S, A) arrays of probabilities, made from value arrays.

A policy pi is an array ``pi[s, a]`` = pi(a | s) whose rows sum to 1 over the allowed actions
A(s). Value functions are (S,) arrays ``V`` and (S, A) arrays ``Q``; every function here also
accepts a leading batch axis (``Q`` of shape (runs, S, A)).

Ties
----
Greedy choices among equal action values change textbook curves, so how ties are broken is a
documented choice:

* :func:`greedy` returns the *policy* that spreads its probability uniformly over all
  maximising actions (the deterministic, seed-free answer DP needs);
* :func:`greedy_action` picks *one* maximising action uniformly at random through ``rng``
  (what a learning agent does at every step).

Values within ``atol`` of the maximum count as ties, so that rounding noise of a sweep does not
decide the policy.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

from rlbook._api import namespace
from rlbook._typing import DiscreteSimulator
from rlbook._validation import (
    PROB_TOL,
    RNGLike,
    check_positive,
    check_probability,
    check_rng,
)
from rlbook.mdp import FiniteMDP

__all__ = [
    "check_policy",
    "epsilon_greedy",
    "greedy",
    "greedy_action",
    "random_action",
    "row_max",
    "sample",
    "sample_cumulative",
    "sample_rows",
    "softmax",
    "uniform",
]


def row_max(Q: np.ndarray) -> np.ndarray:
    """``Q.max(axis=-1, keepdims=True)``, computed one action column at a time.

    numpy reduces a short last axis (A = 4 actions of 1000 runs) row by row, an order of
    magnitude slower than an elementwise ``np.maximum`` over the A columns; this helper is on
    every learning step. Long rows (more than ``_COLUMNS`` actions) use ``argmax`` and a gather.
    NaN propagates as in ``Q.max``.

    Parameters
    ----------
    Q : ndarray, shape (..., A)
        Values with the actions on the last axis.

    Returns
    -------
    ndarray, shape (..., 1)
        The maximum of each row.
    """
    Q = np.asarray(Q)
    if not 0 < Q.shape[-1] <= _COLUMNS:
        return np.take_along_axis(Q, Q.argmax(axis=-1)[..., None], axis=-1)
    best = Q[..., 0]
    for a in range(1, Q.shape[-1]):
        best = np.maximum(best, Q[..., a])
    return best[..., None]


def _set_tables(width: int) -> tuple[np.ndarray, ...]:
    """Lookup tables for every set of ``width`` actions, coded as bits (bit a for action a).

    For each code: whether the set has several members, its size, its members in increasing
    order (then zeros), and its first member.
    """
    bits = (np.arange(2**width)[:, None] >> np.arange(width)) & 1
    size = bits.sum(axis=1).astype(np.uint8)
    members = np.argsort(1 - bits, axis=1, kind="stable").astype(np.intp)  # set bits first
    tables = (size > 1, size, members, members[:, 0].copy())
    for table in tables:
        table.setflags(write=False)
    return tables


#: Rows of up to this many actions take their maximum column by column.
_COLUMNS = 16
#: Sets of up to 8 actions, coded as one byte: looked up instead of searched.
_SEVERAL, _SET_SIZE, _SET_MEMBER, _SET_FIRST = _set_tables(8)
_BIT = np.array([1, 2, 4, 8, 16, 32, 64, 128], dtype=np.uint8)
_BIT.setflags(write=False)


def _uniform_member(mask: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The index of one True entry of each row of ``mask`` (..., A), uniformly at random.

    Rows without a True entry give 0. With A <= 8, each row's set is coded as one byte, so
    the choice is a table lookup and random numbers are drawn only for the rows whose set has
    several members; longer rows draw a random key per entry and take the largest.
    """
    A = mask.shape[-1]
    flat = mask.reshape(-1, A)
    if A > 8:
        return np.where(flat, rng.random(flat.shape), -1.0).argmax(axis=-1).reshape(mask.shape[:-1])
    code = flat.view(np.uint8) @ _BIT[:A]  # one byte per row: bit a set when entry a is
    choice = _SET_FIRST[code]  # the only member of a set of one
    several = _SEVERAL[code].nonzero()[0]
    if several.size:
        code = code[several]
        k = (rng.random(several.size) * _SET_SIZE[code]).astype(np.intp)  # u n < n for u < 1
        choice[several] = _SET_MEMBER[code, k]
    return choice.reshape(mask.shape[:-1])


def _masked(Q: np.ndarray, allowed: np.ndarray | None) -> np.ndarray:
    Q = np.asarray(Q, dtype=float)
    if allowed is None:
        return Q
    return np.where(allowed, Q, -np.inf)


def uniform(mdp: DiscreteSimulator) -> np.ndarray:
    """The equiprobable random policy over each state's allowed actions, shape (S, A).

    Parameters
    ----------
    mdp : FiniteMDP or DiscreteSimulator
        The MDP whose action sets A(s) (``mdp.allowed``) the policy spreads over.

    Returns
    -------
    ndarray, shape (S, A)
        pi(a | s) = 1 / |A(s)| for a in A(s), 0 outside A(s).

    Examples
    --------
    >>> import rlbook as rl
    >>> rl.policy.uniform(rl.envs.make("gridworld"))[1].tolist()
    [0.25, 0.25, 0.25, 0.25]
    """
    allowed = mdp.allowed.astype(float)
    return allowed / allowed.sum(axis=1, keepdims=True)


def greedy(Q: np.ndarray, allowed: np.ndarray | None = None, *, atol: float = 1e-9) -> np.ndarray:
    """The greedy policy of ``Q``: uniform over the actions within ``atol`` of the maximum.

    Parameters
    ----------
    Q : array, shape (..., S, A)
        Action values.
    allowed : bool array, shape (S, A), optional
        The action sets A(s); actions outside them get probability 0.
    atol : float
        Values this close to the row's maximum count as ties.

    Returns
    -------
    ndarray, shape (..., S, A)
        pi(a | s).

    Examples
    --------
    >>> import numpy as np
    >>> greedy(np.array([[1.0, 3.0, 3.0]])).tolist()
    [[0.0, 0.5, 0.5]]
    """
    Q = _masked(Q, allowed)
    best = row_max(Q)
    ties = Q >= best - atol
    if allowed is not None:  # when every allowed value is -inf, -inf >= -inf holds everywhere
        ties &= allowed
    return ties / ties.sum(axis=-1, keepdims=True)


def greedy_action(
    Q: np.ndarray, allowed: np.ndarray | None = None, rng: RNGLike = None
) -> np.ndarray:
    """One maximising action per row of ``Q`` (..., A), ties broken uniformly at random.

    Parameters
    ----------
    Q : array, shape (..., A)
        Action values, actions on the last axis (e.g. (S, A) or (runs, A)).
    allowed : bool array, broadcastable to the shape of ``Q``, optional
        The actions that may be picked; all of them by default.
    rng : None, int, numpy.random.SeedSequence or numpy.random.Generator
        Randomness of the tie-breaking; a seed or None makes a new Generator.

    Returns
    -------
    ndarray of int, shape ``Q.shape[:-1]``
        The index of the chosen action of each row; only exact ties are broken at random.
    """
    rng = check_rng(rng)
    Q = _masked(Q, allowed)
    ties = Q == row_max(Q)
    if allowed is not None:  # as in greedy: a masked -inf never ties with the maximum
        ties &= allowed
    return _uniform_member(ties, rng)[()]


def random_action(allowed: np.ndarray, rng: RNGLike = None) -> np.ndarray:
    """One action per row drawn uniformly from the allowed ones (the exploring move).

    Parameters
    ----------
    allowed : bool array, shape (..., A)
        The actions that may be picked in each row, e.g. ``mdp.allowed[s]`` for states ``s``.
    rng : None, int, numpy.random.SeedSequence or numpy.random.Generator
        Randomness of the draw; a seed or None makes a new Generator.

    Returns
    -------
    ndarray of int, shape ``allowed.shape[:-1]``
        The index of the chosen action of each row (0 for a row that allows none).

    Examples
    --------
    >>> import numpy as np
    >>> random_action(np.array([[False, True, False], [True, False, False]]), rng=0).tolist()
    [1, 0]
    """
    return _uniform_member(np.asarray(allowed, dtype=bool), check_rng(rng))[()]


def epsilon_greedy(
    Q: np.ndarray, epsilon: float, allowed: np.ndarray | None = None, *, atol: float = 1e-9
) -> np.ndarray:
    """The epsilon-greedy policy: epsilon / |A(s)| on every action, the rest on the greedy ones.

    Parameters
    ----------
    Q : array, shape (..., S, A)
        Action values, actions on the last axis.
    epsilon : float
        Probability of exploring, in [0, 1]: an action drawn uniformly from A(s).
    allowed : bool array, shape (S, A), optional
        The action sets A(s); actions outside them get probability 0. All actions by default.
    atol : float
        Values this close to the row's maximum count as ties, which share the greedy part.

    Returns
    -------
    ndarray, shape (..., S, A)
        pi(a | s) = epsilon / |A(s)| + (1 - epsilon) * greedy(a | s).
    """
    epsilon = check_probability("epsilon", epsilon)
    Q = np.asarray(Q, dtype=float)
    mask = np.ones(Q.shape, bool) if allowed is None else np.broadcast_to(allowed, Q.shape)
    explore = mask / mask.sum(axis=-1, keepdims=True)
    return epsilon * explore + (1.0 - epsilon) * greedy(Q, allowed, atol=atol)


def softmax(H: np.ndarray, tau: float = 1.0, allowed: np.ndarray | None = None) -> np.ndarray:
    """The Gibbs (Boltzmann) policy pi(a | s) proportional to exp(H[s, a] / tau).

    Parameters
    ----------
    H : array, shape (..., A)
        Action preferences (or action values), actions on the last axis.
    tau : float
        Temperature, positive: large values flatten the policy, small ones make it greedy.
    allowed : bool array, broadcastable to the shape of ``H``, optional
        The actions that may be taken; the others get probability 0. All actions by default.

    Returns
    -------
    ndarray, the shape of ``H``
        pi(a | s), each row summing to 1.
    """
    tau = check_positive("tau", tau)
    H = _masked(H, allowed) / tau
    z = np.exp(H - row_max(H))
    return z / z.sum(axis=-1, keepdims=True)


def sample(policy: np.ndarray, s: np.ndarray, rng: RNGLike = None) -> np.ndarray:
    """Draw actions a ~ pi(. | s) for an array of states ``s`` (one numpy call).

    Parameters
    ----------
    policy : array, shape (S, A) or (..., S, A)
        pi(a | s); leading batch axes broadcast against the shape of ``s``, and run ``i``
        then uses ``policy[i]`` in state ``s[i]``.
    s : int or array of int
        The state index of each run.
    rng : None, int, numpy.random.SeedSequence or numpy.random.Generator
        Randomness of the draws; a seed or None makes a new Generator.

    Returns
    -------
    ndarray of int, the shape of ``s``
        One action index per state.
    """
    rng = check_rng(rng)
    s = np.asarray(s)
    policy = np.asarray(policy, dtype=float)
    if policy.ndim == 2:
        rows = policy[s]
    else:  # one policy per run: pick row s[i] of policy[i]
        rows = np.take_along_axis(policy, s[..., None, None], axis=-2)[..., 0, :]
    return sample_rows(rows, rng)


def sample_rows(probs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One draw from each row of probabilities: the first index whose cumulative sum exceeds u.

    The one categorical sampler of the package: with u ~ U[0, sum of the row) drawn per row,
    the index is the number of cumulative sums <= u (never past the last index).

    Parameters
    ----------
    probs : ndarray, shape (..., A)
        Non-negative weights; each row is normalised by its own sum.
    rng : numpy.random.Generator
        One uniform per row.

    Returns
    -------
    ndarray of int, shape (...)
        The index drawn from each row.
    """
    return sample_cumulative(np.cumsum(probs, axis=-1), rng)


def sample_cumulative(cum: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """:func:`sample_rows` given the rows' cumulative sums (for a policy drawn from often).

    Parameters
    ----------
    cum : ndarray, shape (..., A)
        ``np.cumsum(probs, axis=-1)`` of the rows.
    rng : numpy.random.Generator
        One uniform per row.

    Returns
    -------
    ndarray of int, shape (...)
        The index drawn from each row, the same as :func:`sample_rows` draws.
    """
    u = rng.random((*cum.shape[:-1], 1)) * cum[..., -1:]
    return np.minimum((u >= cum).sum(axis=-1), cum.shape[-1] - 1)


def check_policy(env: DiscreteSimulator, policy: object, name: str = "policy") -> np.ndarray:
    """``policy`` as an (S, A) float array of probabilities over A(s), or a clear ValueError.

    The one policy check of the package (DP, Monte Carlo and TD prediction all use it).

    Parameters
    ----------
    env : FiniteMDP or DiscreteSimulator
        What the policy is for: its shape and action sets A(s), and for a FiniteMDP its
        terminal states (whose rows may be anything that is 0 outside A(s)) and labels.
    policy : array, shape (S, A)
        pi(a | s): finite, non-negative, 0 outside A(s), each non-terminal row summing to 1
        (within 1e-8).
    name : str
        What the caller calls it in messages (``"policy"``, ``"target"``, ``"behavior"``).

    Returns
    -------
    ndarray, shape (S, A)
        ``policy`` as floats (a new array unless it already was one).

    Raises
    ------
    ValueError
        Naming the first state and action where ``policy`` breaks a rule.
    """
    pi = np.asarray(policy, dtype=float)
    S, A = env.n_states, env.n_actions
    if pi.shape != (S, A):
        raise ValueError(f"{name} must have shape (S, A) = {(S, A)}, got {pi.shape}")
    states: Sequence[Hashable]
    actions: Sequence[Hashable]
    if isinstance(env, FiniteMDP):
        states, actions, live = env.state_labels, env.action_labels, ~env.terminal
    else:
        states, actions, live = range(S), range(A), np.ones(S, bool)
    bad = np.argwhere(~np.isfinite(pi) | (pi < 0))
    if bad.size:
        s, a = bad[0]
        raise ValueError(
            f"{name}: probability of action {actions[a]!r} in state {states[s]!r} is "
            f"{pi[s, a]:g}, not in [0, 1]"
        )
    outside = np.argwhere((pi > 0) & ~np.asarray(env.allowed))
    if outside.size:
        s, a = outside[0]
        raise ValueError(
            f"{name}: action {actions[a]!r} is not allowed in state {states[s]!r} but has "
            f"probability {pi[s, a]:g}"
        )
    totals = pi.sum(axis=1)
    unnormalised = np.flatnonzero(live & (np.abs(totals - 1) > PROB_TOL))
    if unnormalised.size:
        s = unnormalised[0]
        raise ValueError(
            f"{name}: probabilities in state {states[s]!r} sum to {totals[s]:.12g}, not 1"
        )
    return pi


#: Names a reader may try.
GUESSES = {
    "random": "the equiprobable random policy is rl.policy.uniform(mdp)",
    "equiprobable": "the equiprobable random policy is rl.policy.uniform(mdp)",
    "random_policy": "the equiprobable random policy is rl.policy.uniform(mdp)",
    "greedy_policy": "rl.policy.greedy(Q) (or rl.dp.greedy_policy(mdp, V) from state values)",
    "boltzmann": "Boltzmann (softmax) probabilities are rl.policy.softmax(H, tau)",
}

__getattr__, __dir__ = namespace(__name__, __all__, GUESSES)
