"""Bandit algorithms, one run, one step at a time (Sutton & Barto, 2nd ed., chapter 2).

Each function plays ``steps`` steps of one run on a :class:`rlbook.bandits.Bandit` (for
example ``rl.bandits.make("testbed")``): the run's true values q*(a) are drawn once with
``bandit.true_values(None, rng)``, a reward with ``bandit.rewards(q_star, A, rng)``, and on a
non-stationary bandit q* takes its random-walk step with ``bandit.drift(q_star, rng)`` after
every step. Greedy ties are broken uniformly at random. The fast versions, which play many
runs in lockstep, are :mod:`rlbook.bandits`.

Every function returns ``(estimates, rewards, optimal)``: the learner's final Q (or H), the
reward R_t of each step, and whether A_t was an optimal action for the q* of that step.
"""

from __future__ import annotations

import numpy as np

from rlbook.bandits.problems import Bandit


def epsilon_greedy(
    bandit: Bandit,
    *,
    steps: int,
    epsilon: float,
    alpha: float | None = None,
    initial: float = 0.0,
    rng: np.random.Generator | int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A simple bandit algorithm: epsilon-greedy with incremental action values (section 2.4).

    Q(a) <- initial, N(a) <- 0 for every a; then, at each step,

        A <- argmax_a Q(a) with probability 1 - epsilon (ties at random), else a random action
        R <- bandit(A)
        N(A) <- N(A) + 1
        Q(A) <- Q(A) + 1/N(A) [R - Q(A)]      (or alpha [R - Q(A)], section 2.5)

    Parameters
    ----------
    bandit : Bandit
        The bandit problem, e.g. ``rl.bandits.make("testbed")``.
    steps : int
        The number of time steps.
    epsilon : float
        The probability of a random action, in [0, 1].
    alpha : float, optional
        A constant step size; sample averages (step size 1/N(A)) by default.
    initial : float
        The initial estimates Q_1(a) (5 for the optimistic values of section 2.6).
    rng : None, int or numpy.random.Generator
        The randomness of the bandit and of the choices.

    Returns
    -------
    Q : ndarray, shape (k,)
        The final action-value estimates.
    rewards : ndarray, shape (steps,)
        R_t of every step.
    optimal : ndarray of bool, shape (steps,)
        Whether A_t was an optimal action.
    """
    rng = np.random.default_rng(rng)
    q_star = bandit.true_values(None, rng)
    Q, N = np.full(bandit.k, float(initial)), np.zeros(bandit.k)
    rewards, optimal = np.zeros(steps), np.zeros(steps, dtype=bool)
    for t in range(steps):
        if rng.random() < epsilon:
            A = rng.integers(bandit.k)
        else:
            A = rng.choice(np.flatnonzero(Q == Q.max()))
        R = float(bandit.rewards(q_star, np.asarray(A), rng))
        N[A] += 1
        Q[A] += (1 / N[A] if alpha is None else alpha) * (R - Q[A])
        rewards[t], optimal[t] = R, q_star[A] == q_star.max()
        q_star = bandit.drift(q_star, rng)
    return Q, rewards, optimal


def ucb(
    bandit: Bandit,
    *,
    steps: int,
    c: float,
    alpha: float | None = None,
    initial: float = 0.0,
    rng: np.random.Generator | int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Upper-confidence-bound action selection (section 2.7, eq. 2.10).

    At each step t = 1, 2, ...

        A_t <- argmax_a [Q_t(a) + c sqrt(ln t / N_t(a))]   (an action with N_t(a) = 0 first)

    ties at random, then N and Q are updated as in :func:`epsilon_greedy`.

    Parameters
    ----------
    bandit : Bandit
        The bandit problem, e.g. ``rl.bandits.make("testbed")``.
    steps : int
        The number of time steps.
    c : float
        The degree of exploration, >= 0 (2 in Figure 2.4).
    alpha : float, optional
        A constant step size; sample averages (step size 1/N(A)) by default.
    initial : float
        The initial estimates Q_1(a).
    rng : None, int or numpy.random.Generator
        The randomness of the bandit and of the tie-breaking.

    Returns
    -------
    Q : ndarray, shape (k,)
        The final action-value estimates.
    rewards : ndarray, shape (steps,)
        R_t of every step.
    optimal : ndarray of bool, shape (steps,)
        Whether A_t was an optimal action.
    """
    rng = np.random.default_rng(rng)
    q_star = bandit.true_values(None, rng)
    Q, N = np.full(bandit.k, float(initial)), np.zeros(bandit.k)
    rewards, optimal = np.zeros(steps), np.zeros(steps, dtype=bool)
    for t in range(1, steps + 1):
        if np.any(N == 0):  # an untried action is a maximising action
            A = rng.choice(np.flatnonzero(N == 0))
        else:
            U = Q + c * np.sqrt(np.log(t) / N)
            A = rng.choice(np.flatnonzero(U == U.max()))
        R = float(bandit.rewards(q_star, np.asarray(A), rng))
        N[A] += 1
        Q[A] += (1 / N[A] if alpha is None else alpha) * (R - Q[A])
        rewards[t - 1], optimal[t - 1] = R, q_star[A] == q_star.max()
        q_star = bandit.drift(q_star, rng)
    return Q, rewards, optimal


def gradient_bandit(
    bandit: Bandit,
    *,
    steps: int,
    alpha: float,
    baseline: bool = True,
    rng: np.random.Generator | int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The gradient bandit algorithm, with the average reward as baseline (section 2.8).

    H(a) <- 0 for every a; then, at each step t = 1, 2, ...

        pi_t(a) = exp(H(a)) / sum_b exp(H(b))                       (eq. 2.11)
        A_t ~ pi_t,  R_t <- bandit(A_t)
        H(a) <- H(a) + alpha (R_t - Rbar_t) (1{a = A_t} - pi_t(a))   for every a (eq. 2.12)

    where Rbar_t is the average of the rewards up to but not including time t, and
    Rbar_1 = R_1 (so the first step changes nothing); ``baseline=False`` takes Rbar_t = 0.

    Parameters
    ----------
    bandit : Bandit
        The bandit problem, e.g. ``rl.bandits.make("testbed", mean=4)`` (Figure 2.5).
    steps : int
        The number of time steps.
    alpha : float
        The step size, > 0.
    baseline : bool
        Whether to subtract the average reward Rbar_t.
    rng : None, int or numpy.random.Generator
        The randomness of the bandit and of the choices.

    Returns
    -------
    H : ndarray, shape (k,)
        The final action preferences (their softmax is the policy).
    rewards : ndarray, shape (steps,)
        R_t of every step.
    optimal : ndarray of bool, shape (steps,)
        Whether A_t was an optimal action.
    """
    rng = np.random.default_rng(rng)
    q_star = bandit.true_values(None, rng)
    H, Rbar = np.zeros(bandit.k), 0.0
    rewards, optimal = np.zeros(steps), np.zeros(steps, dtype=bool)
    for t in range(1, steps + 1):
        pi = np.exp(H - H.max())
        pi /= pi.sum()
        A = rng.choice(bandit.k, p=pi)
        R = float(bandit.rewards(q_star, np.asarray(A), rng))
        if baseline and t == 1:
            Rbar = R
        one_hot = np.arange(bandit.k) == A
        H += alpha * (R - Rbar) * (one_hot - pi)
        if baseline:
            Rbar = Rbar + (R - Rbar) / t  # the average of R_1..R_t: the baseline of step t + 1
        rewards[t - 1], optimal[t - 1] = R, q_star[A] == q_star.max()
        q_star = bandit.drift(q_star, rng)
    return H, rewards, optimal
