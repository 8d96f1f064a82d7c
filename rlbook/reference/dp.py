"""Dynamic programming, one state at a time (Sutton & Barto, 2nd ed., chapter 4).

The boxed algorithms of sections 4.1, 4.3 and 4.4 on a :class:`rlbook.FiniteMDP`, through its
dense views ``mdp.P[s, a, s']`` = p(s' | s, a) and ``mdp.R[s, a]`` = r(s, a), the expected
reward, so that

    sum_{s', r} p(s', r | s, a) [r + gamma V(s')] = r(s, a) + gamma sum_{s'} p(s' | s, a) V(s').

A sweep is a Python loop over the states. Terminal states are never backed up: their value
stays 0. Policies are (S, A) arrays of probabilities pi(a | s), 0 outside A(s)
(``mdp.allowed``). The fast versions are :mod:`rlbook.dp`.
"""

from __future__ import annotations

import numpy as np

from rlbook.mdp import FiniteMDP


def _q(mdp: FiniteMDP, V: np.ndarray, s: int | np.integer) -> np.ndarray:
    """q(s, a) = r(s, a) + gamma sum_{s'} p(s' | s, a) V(s') for every action a, shape (A,)."""
    return mdp.R[s] + mdp.gamma * (mdp.P[s] @ V)


def _greedy(mdp: FiniteMDP, V: np.ndarray, s: int, tol: float) -> np.ndarray:
    """pi(. | s) uniform over the actions of A(s) whose q(s, a) is within ``tol`` of the best."""
    q = _q(mdp, V, s)
    best = q[mdp.allowed[s]].max()
    greedy = mdp.allowed[s] & (q >= best - tol)
    return greedy / greedy.sum()


def policy_evaluation(
    mdp: FiniteMDP,
    pi: np.ndarray,
    *,
    tol: float = 1e-8,
    in_place: bool = False,
    V0: np.ndarray | None = None,
) -> np.ndarray:
    """Iterative policy evaluation, for estimating V = v_pi (section 4.1).

    Loop: Delta <- 0; for each non-terminal s:

        v <- V(s)
        V(s) <- sum_a pi(a|s) sum_{s',r} p(s',r|s,a) [r + gamma V(s')]
        Delta <- max(Delta, |v - V(s)|)

    until Delta < tol.

    Parameters
    ----------
    mdp : FiniteMDP
        The MDP whose dynamics the backups use; gamma is ``mdp.gamma``.
    pi : array, shape (S, A)
        The policy evaluated, pi(a | s); its episodes must end when gamma = 1.
    tol : float
        The threshold theta of the book: stop when a sweep changes no value by ``tol``.
    in_place : bool
        True: each backup uses the newest values (the box). False: every backup of a sweep
        uses the values of the sweep before, v_{k+1} from v_k (the numbers of Figure 4.1).
    V0 : array, shape (S,), optional
        The initial values; zeros by default (0 at terminal states whatever is given).

    Returns
    -------
    ndarray, shape (S,)
        V, within about ``tol`` of v_pi.
    """
    V = np.zeros(mdp.n_states) if V0 is None else np.array(V0, dtype=float)
    V[mdp.terminal] = 0.0
    while True:
        delta = 0.0
        old = V if in_place else V.copy()  # the values the backups read
        for s in np.flatnonzero(~mdp.terminal):
            v = V[s]
            V[s] = pi[s] @ _q(mdp, old, s)
            delta = max(delta, abs(v - V[s]))
        if delta < tol:
            return V


def policy_iteration(
    mdp: FiniteMDP, *, tol: float = 1e-8, in_place: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Policy iteration (using iterative policy evaluation), for estimating pi ~ pi* (4.3).

    Start from the equiprobable random policy and V = 0, then repeat

    1. Policy evaluation: V <- v_pi by :func:`policy_evaluation`, started from the last V.
    2. Policy improvement: for each state s,

           pi(s) <- argmax_a sum_{s',r} p(s',r|s,a) [r + gamma V(s')]

       until no state changes its policy (policy-stable).

    A state changes its policy only when some action it takes is more than ``tol`` below the
    best, and then takes the greedy actions (those within ``tol`` of the best) with equal
    probability. Keeping the current actions among equally good ones is what makes the loop
    end: the box's "old-action != pi(s)" can switch between equally good policies forever
    (Exercise 4.4).

    Parameters
    ----------
    mdp : FiniteMDP
        The MDP to solve; gamma is ``mdp.gamma``.
    tol : float
        The threshold of each evaluation, and the margin an action must lose by to be dropped.
    in_place : bool
        The sweep of the evaluations (see :func:`policy_evaluation`).

    Returns
    -------
    V : ndarray, shape (S,)
        v_pi of the final policy.
    pi : ndarray, shape (S, A)
        The final, stable policy pi(a | s).
    """
    pi = mdp.allowed / mdp.allowed.sum(axis=1, keepdims=True)
    V = np.zeros(mdp.n_states)
    while True:
        V = policy_evaluation(mdp, pi, tol=tol, in_place=in_place, V0=V)
        policy_stable = True
        for s in range(mdp.n_states):
            greedy = _greedy(mdp, V, s, tol)
            if np.any((pi[s] > 0) & (greedy == 0)):  # an action of pi(s) is not greedy
                pi[s] = greedy
                policy_stable = False
        if policy_stable:
            return V, pi


def value_iteration(
    mdp: FiniteMDP, *, tol: float = 1e-8, in_place: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Value iteration, for estimating pi ~ pi* (section 4.4).

    Loop: Delta <- 0; for each non-terminal s:

        v <- V(s)
        V(s) <- max_a sum_{s',r} p(s',r|s,a) [r + gamma V(s')]
        Delta <- max(Delta, |v - V(s)|)

    until Delta < tol; then output the greedy policy pi(s) = argmax_a sum p [r + gamma V(s')].

    Parameters
    ----------
    mdp : FiniteMDP
        The MDP to solve; gamma is ``mdp.gamma``; the max runs over A(s).
    tol : float
        The threshold theta of the book; also actions within ``tol`` of the best tie.
    in_place : bool
        True: each backup uses the newest values (the box). False: every backup of a sweep
        uses the values of the sweep before.

    Returns
    -------
    V : ndarray, shape (S,)
        V, approximately v*.
    pi : ndarray, shape (S, A)
        The greedy policy of V: equal probability on the actions within ``tol`` of the best.
    """
    V = np.zeros(mdp.n_states)
    while True:
        delta = 0.0
        old = V if in_place else V.copy()
        for s in np.flatnonzero(~mdp.terminal):
            v = V[s]
            V[s] = _q(mdp, old, s)[mdp.allowed[s]].max()
            delta = max(delta, abs(v - V[s]))
        if delta < tol:
            break
    pi = np.array([_greedy(mdp, V, s, tol) for s in range(mdp.n_states)])
    return V, pi
