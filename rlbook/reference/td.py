"""TD prediction, one run at a time: the boxes of sections 6.1, 7.1, 12.2 and 12.5.

Every learner evaluates a fixed policy pi, an (S, A) array of probabilities, and returns
``(V, history)``: the final state values and the values before the first episode and after
each one, shape (episodes + 1, S).

An episode is a pair ``(S, R)`` of arrays in the book's indexing: ``S[0] .. S[T]`` are the
states and ``R[t + 1]`` is the reward that follows ``S[t]`` (``R[0]`` is unused, NaN). The
policy is fixed, so an episode does not depend on what is learned from it: each learner
takes ``episodes`` either as a number of episodes to play with :func:`run_episode` or as a
list of episodes already played, which is how several learners see the very same episodes.

V(terminal) = 0 throughout, so ``V[S[T]]`` is 0 when the episode ended in a terminal state
and no target needs a branch on termination. An episode cut after ``max_steps`` steps ends in
a non-terminal state, and its last targets bootstrap from V(S_T).

A seed gives these functions the episodes that ``rl.td.prediction`` and the other fast
methods play with the same seed and ``runs=None``: :func:`run_episode` draws its random
numbers in the order of their lockstep loop.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rlbook.mdp import FiniteMDP

Episode = tuple[np.ndarray, np.ndarray]
RNG = None | int | np.random.Generator


def run_episode(
    mdp: FiniteMDP, pi: np.ndarray, rng: RNG = None, max_steps: int = 100_000
) -> Episode:
    """Play one episode of policy pi: S_0 from the start distribution, then A_t ~ pi(. | S_t).

    The episode ends on entering a terminal state, or is cut after ``max_steps`` steps.

    Parameters
    ----------
    mdp : FiniteMDP
        The environment, stepped with its scalar simulator ``mdp.step(s, a, rng)``.
    pi : array, shape (S, A)
        The policy pi(a | s).
    rng : None, int or numpy.random.Generator
        The randomness of the start state, the actions and the outcomes.
    max_steps : int
        The most steps the episode may take.

    Returns
    -------
    (ndarray of int, ndarray of float)
        ``S`` of shape (T + 1,) and ``R`` of shape (T + 1,), with ``R[t + 1]`` the reward
        that follows ``S[t]`` and ``R[0] = nan``.

    Examples
    --------
    >>> import rlbook as rl
    >>> walk = rl.envs.make("random-walk")
    >>> S, R = run_episode(walk, rl.policy.uniform(walk), rng=0)
    >>> bool(S[0] == 3 and walk.terminal[S[-1]] and len(R) == len(S))
    True
    """
    rng = np.random.default_rng(rng)
    S, R = [int(mdp.reset(rng))], [np.nan]
    for _ in range(max_steps):
        # A ~ pi(. | S) by inverting the cumulative probabilities, the draw of rl.policy.sample
        cdf = np.cumsum(pi[S[-1]])
        A = min(int(np.searchsorted(cdf, rng.random() * cdf[-1], side="right")), len(cdf) - 1)
        s_next, r, terminated = mdp.step(S[-1], A, rng)
        S.append(int(s_next))
        R.append(float(r))
        if terminated:
            break
    return np.array(S), np.array(R)


def _episodes(
    mdp: FiniteMDP,
    pi: np.ndarray,
    episodes: int | Sequence[Episode],
    max_steps: int,
    rng: RNG,
) -> list[Episode]:
    """``episodes`` as given when it is a list of (S, R), else that many played with ``rng``."""
    if isinstance(episodes, (int, np.integer)):
        rng = np.random.default_rng(rng)
        return [run_episode(mdp, pi, rng, max_steps) for _ in range(episodes)]
    return list(episodes)


def _start(mdp: FiniteMDP, initial: float | np.ndarray) -> np.ndarray:
    """The initial values as a new float array, 0 at the terminal states."""
    return np.where(mdp.terminal, 0.0, np.asarray(initial, dtype=float))


def td0(
    mdp: FiniteMDP,
    pi: np.ndarray,
    *,
    episodes: int | Sequence[Episode],
    alpha: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = 100_000,
    rng: RNG = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Tabular TD(0) for estimating v_pi (section 6.1).

    At every step of every episode::

        V(S) <- V(S) + alpha [R + gamma V(S') - V(S)]

    Parameters
    ----------
    mdp : FiniteMDP
        The environment.
    pi : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    episodes : int or list of (S, R)
        How many episodes to play, or the episodes themselves.
    alpha : float
        Step size.
    gamma : float, optional
        Discount; ``mdp.gamma`` by default.
    initial : float or array of shape (S,)
        Initial values; V(terminal) is 0 whatever they say.
    max_steps : int
        Cap on the length of a played episode.
    rng : None, int or numpy.random.Generator
        The randomness of the played episodes.

    Returns
    -------
    V : ndarray, shape (S,)
        The estimate of v_pi.
    history : ndarray, shape (episodes + 1, S)
        V before the first episode and after each episode.

    Examples
    --------
    >>> import rlbook as rl
    >>> walk = rl.envs.make("random-walk")
    >>> V, history = td0(walk, rl.policy.uniform(walk), episodes=20, alpha=0.1, initial=0.5,
    ...                  rng=0)
    >>> history.shape, bool(V[1] < 0.5 < V[5])
    ((21, 7), True)
    """
    gamma = mdp.gamma if gamma is None else gamma
    V = _start(mdp, initial)
    history = [V.copy()]
    for S, R in _episodes(mdp, pi, episodes, max_steps, rng):
        for t in range(len(S) - 1):
            V[S[t]] += alpha * (R[t + 1] + gamma * V[S[t + 1]] - V[S[t]])
        history.append(V.copy())
    return V, np.array(history)


def n_step_td(
    mdp: FiniteMDP,
    pi: np.ndarray,
    *,
    episodes: int | Sequence[Episode],
    n: int,
    alpha: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = 100_000,
    rng: RNG = None,
) -> tuple[np.ndarray, np.ndarray]:
    """n-step TD for estimating v_pi (section 7.1).

    At time t, for tau = t - n + 1 >= 0::

        G <- sum_{i = tau+1}^{min(tau+n, T)} gamma^(i-tau-1) R_i
        if tau + n < T:  G <- G + gamma^n V(S_{tau+n})
        V(S_tau) <- V(S_tau) + alpha [G - V(S_tau)]

    until tau = T - 1. An episode cut at ``max_steps`` also bootstraps the targets of its last
    n - 1 updates, made at t >= T when no step is left, from V(S_T) as it was at the cut.

    Parameters
    ----------
    mdp : FiniteMDP
        The environment.
    pi : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    episodes : int or list of (S, R)
        How many episodes to play, or the episodes themselves.
    n : int
        The number of steps of the return, >= 1.
    alpha : float
        Step size.
    gamma : float, optional
        Discount; ``mdp.gamma`` by default.
    initial : float or array of shape (S,)
        Initial values; V(terminal) is 0 whatever they say.
    max_steps : int
        Cap on the length of a played episode.
    rng : None, int or numpy.random.Generator
        The randomness of the played episodes.

    Returns
    -------
    V : ndarray, shape (S,)
        The estimate of v_pi.
    history : ndarray, shape (episodes + 1, S)
        V before the first episode and after each episode.
    """
    gamma = mdp.gamma if gamma is None else gamma
    V = _start(mdp, initial)
    history = [V.copy()]
    for S, R in _episodes(mdp, pi, episodes, max_steps, rng):
        T = len(S) - 1
        for t in range(T + n - 1):
            if t == T:
                V_T = V[S[T]]  # the value the updates after the last step bootstrap from
            tau = t - n + 1
            if tau >= 0:
                h = min(tau + n, T)
                G = sum(gamma ** (i - tau - 1) * R[i] for i in range(tau + 1, h + 1))
                G += gamma ** (h - tau) * (V[S[h]] if t < T else V_T)  # 0 if S_T is terminal
                V[S[tau]] += alpha * (G - V[S[tau]])
        history.append(V.copy())
    return V, np.array(history)


def td_lambda(
    mdp: FiniteMDP,
    pi: np.ndarray,
    *,
    episodes: int | Sequence[Episode],
    alpha: float,
    lam: float,
    trace: str = "accumulating",
    offline: bool = False,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = 100_000,
    rng: RNG = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Tabular TD(lambda) for estimating v_pi (section 12.2), x(s) the one-hot vector of s.

    With z = 0 at the start of every episode, at every step::

        z <- gamma lam z + x(S)                                  (accumulating trace)
             gamma lam z, then z(S) <- 1                         (replacing trace)
             gamma lam z + (1 - alpha gamma lam z(S)) x(S)       (dutch trace, eq. 12.11)
        delta <- R + gamma V(S') - V(S)
        V <- V + alpha delta z

    ``offline=True`` keeps V fixed during an episode and adds the sum of its increments
    alpha delta z at its end.

    Parameters
    ----------
    mdp : FiniteMDP
        The environment.
    pi : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    episodes : int or list of (S, R)
        How many episodes to play, or the episodes themselves.
    alpha : float
        Step size.
    lam : float
        Trace decay rate lambda.
    trace : {"accumulating", "replacing", "dutch"}
        The kind of eligibility trace.
    offline : bool
        Apply an episode's increments at its end instead of at every step.
    gamma : float, optional
        Discount; ``mdp.gamma`` by default.
    initial : float or array of shape (S,)
        Initial values; V(terminal) is 0 whatever they say.
    max_steps : int
        Cap on the length of a played episode.
    rng : None, int or numpy.random.Generator
        The randomness of the played episodes.

    Returns
    -------
    V : ndarray, shape (S,)
        The estimate of v_pi.
    history : ndarray, shape (episodes + 1, S)
        V before the first episode and after each episode.
    """
    if trace not in ("accumulating", "replacing", "dutch"):
        raise ValueError(f"trace must be 'accumulating', 'replacing' or 'dutch', got {trace!r}")
    gamma = mdp.gamma if gamma is None else gamma
    V = _start(mdp, initial)
    history = [V.copy()]
    for S, R in _episodes(mdp, pi, episodes, max_steps, rng):
        z, increments = np.zeros_like(V), np.zeros_like(V)
        for t in range(len(S) - 1):
            s = S[t]
            z_s = z[s]  # z^T x(S), before the decay
            z *= gamma * lam
            if trace == "accumulating":
                z[s] += 1.0
            elif trace == "replacing":
                z[s] = 1.0
            else:
                z[s] += 1.0 - alpha * gamma * lam * z_s
            delta = R[t + 1] + gamma * V[S[t + 1]] - V[s]
            if offline:
                increments += alpha * delta * z
            else:
                V += alpha * delta * z
        V += increments
        history.append(V.copy())
    return V, np.array(history)


def true_online_td_lambda(
    mdp: FiniteMDP,
    pi: np.ndarray,
    *,
    episodes: int | Sequence[Episode],
    alpha: float,
    lam: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = 100_000,
    rng: RNG = None,
) -> tuple[np.ndarray, np.ndarray]:
    """True online TD(lambda) for estimating v_pi (section 12.5), x(s) the one-hot vector of s.

    With z = 0 and V_old = 0 at the start of every episode, at every step::

        V <- V(S);  V' <- V(S')                                  (0 if S' is terminal)
        delta <- R + gamma V' - V
        z <- gamma lam z + (1 - alpha gamma lam z^T x(S)) x(S)
        V <- V + alpha (delta + V - V_old) z - alpha (V - V_old) x(S)
        V_old <- V'

    Parameters
    ----------
    mdp : FiniteMDP
        The environment.
    pi : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    episodes : int or list of (S, R)
        How many episodes to play, or the episodes themselves.
    alpha : float
        Step size.
    lam : float
        Trace decay rate lambda.
    gamma : float, optional
        Discount; ``mdp.gamma`` by default.
    initial : float or array of shape (S,)
        Initial values; V(terminal) is 0 whatever they say.
    max_steps : int
        Cap on the length of a played episode.
    rng : None, int or numpy.random.Generator
        The randomness of the played episodes.

    Returns
    -------
    V : ndarray, shape (S,)
        The estimate of v_pi.
    history : ndarray, shape (episodes + 1, S)
        V before the first episode and after each episode.
    """
    gamma = mdp.gamma if gamma is None else gamma
    V = _start(mdp, initial)
    history = [V.copy()]
    for S, R in _episodes(mdp, pi, episodes, max_steps, rng):
        z, v_old = np.zeros_like(V), 0.0
        for t in range(len(S) - 1):
            s = S[t]
            v, v_next = V[s], V[S[t + 1]]
            delta = R[t + 1] + gamma * v_next - v
            z_s = z[s]
            z *= gamma * lam
            z[s] += 1.0 - alpha * gamma * lam * z_s
            V += alpha * (delta + v - v_old) * z
            V[s] -= alpha * (v - v_old)
            v_old = v_next
        history.append(V.copy())
    return V, np.array(history)


def n_step_return(
    R: np.ndarray, v: np.ndarray | Sequence[float], t: int, n: int, gamma: float
) -> float:
    """The n-step return (eq. 7.1).

    ::

        G_{t:t+n} = R_{t+1} + gamma R_{t+2} + ... + gamma^(n-1) R_{t+n} + gamma^n v_{t+n}

    Parameters
    ----------
    R : array, shape (T + 1,)
        The rewards of the episode, ``R[i]`` is R_i.
    v : sequence of float
        ``v[k]`` is the value bootstrapped from at S_k (0 at a terminal S_T).
    t : int
        The time of the state whose return it is.
    n : int
        The number of rewards, t + n <= T.
    gamma : float
        Discount.

    Returns
    -------
    float
        G_{t:t+n}.
    """
    return sum(gamma ** (i - t - 1) * R[i] for i in range(t + 1, t + n + 1)) + gamma**n * v[t + n]


def truncated_lambda_return(
    R: np.ndarray, v: np.ndarray | Sequence[float], t: int, h: int, lam: float, gamma: float
) -> float:
    """The truncated lambda-return (eq. 12.9), the weighted average of n-step returns.

    ::

        G^lambda_{t:h} = (1 - lam) sum_{n=1}^{h-t-1} lam^(n-1) G_{t:t+n} + lam^(h-t-1) G_{t:h}

    With h = T it is the lambda-return G^lambda_t of eq. 12.3 (G_{t:T} = G_t when S_T is
    terminal).

    Parameters
    ----------
    R : array, shape (T + 1,)
        The rewards of the episode, ``R[i]`` is R_i.
    v : sequence of float
        ``v[k]`` is the value bootstrapped from at S_k (0 at a terminal S_T).
    t : int
        The time of the state whose return it is.
    h : int
        The horizon, t < h <= T.
    lam : float
        The weight lambda.
    gamma : float
        Discount.

    Returns
    -------
    float
        G^lambda_{t:h}.
    """
    G = [n_step_return(R, v, t, n, gamma) for n in range(1, h - t + 1)]  # G_{t:t+1} .. G_{t:h}
    weights = [(1 - lam) * lam ** (n - 1) for n in range(1, h - t)] + [lam ** (h - t - 1)]
    return sum(weight * G_n for weight, G_n in zip(weights, G, strict=True))


def offline_lambda_return(
    mdp: FiniteMDP,
    pi: np.ndarray,
    *,
    episodes: int | Sequence[Episode],
    alpha: float,
    lam: float,
    summed: bool = False,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = 100_000,
    rng: RNG = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The offline lambda-return algorithm (section 12.1), from the definition (eq. 12.3).

    At the end of each episode, with every G^lambda_t computed from the values of the
    episode's start, for t = 0 .. T-1 in turn::

        V(S_t) <- V(S_t) + alpha [G^lambda_t - V(S_t)]                          (eq. 12.4)

    ``summed=True`` takes every V(S_t) of that rule from the episode's start too, so the
    updates add up: this is offline TD(lambda) with accumulating traces.

    Parameters
    ----------
    mdp : FiniteMDP
        The environment.
    pi : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    episodes : int or list of (S, R)
        How many episodes to play, or the episodes themselves.
    alpha : float
        Step size.
    lam : float
        The weight lambda of the lambda-return.
    summed : bool
        Make every update from the values of the episode's start.
    gamma : float, optional
        Discount; ``mdp.gamma`` by default.
    initial : float or array of shape (S,)
        Initial values; V(terminal) is 0 whatever they say.
    max_steps : int
        Cap on the length of a played episode.
    rng : None, int or numpy.random.Generator
        The randomness of the played episodes.

    Returns
    -------
    V : ndarray, shape (S,)
        The estimate of v_pi.
    history : ndarray, shape (episodes + 1, S)
        V before the first episode and after each episode.
    """
    gamma = mdp.gamma if gamma is None else gamma
    V = _start(mdp, initial)
    history = [V.copy()]
    for S, R in _episodes(mdp, pi, episodes, max_steps, rng):
        T, v = len(S) - 1, V[S]  # v[k]: V(S_k) at the episode's start
        targets = [truncated_lambda_return(R, v, t, T, lam, gamma) for t in range(T)]
        for t in range(T):
            V[S[t]] += alpha * (targets[t] - (v[t] if summed else V[S[t]]))
        history.append(V.copy())
    return V, np.array(history)


def online_lambda_return(
    mdp: FiniteMDP,
    pi: np.ndarray,
    *,
    episodes: int | Sequence[Episode],
    alpha: float,
    lam: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = 100_000,
    rng: RNG = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The online lambda-return algorithm (section 12.4), from the definition.

    At every horizon h = 1 .. T the episode's updates are redone from its start w^h_0 (the
    values at the start of the episode) with the truncated lambda-returns::

        w^h_{t+1} <- w^h_t + alpha [G^lambda_{t:h} - w^h_t(S_t)],   t = 0 .. h-1

    where each n-step return G_{t:t+n} in G^lambda_{t:h} bootstraps from w_{t+n-1} = w^{t+n-1}
    _{t+n-1}, the values of the horizon before it. V after the episode is w_T = w^T_T. It
    costs O(T^3) per episode: use it on short episodes (true online TD(lambda) computes the
    same values at the cost of TD(lambda)).

    Parameters
    ----------
    mdp : FiniteMDP
        The environment.
    pi : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    episodes : int or list of (S, R)
        How many episodes to play, or the episodes themselves.
    alpha : float
        Step size.
    lam : float
        The weight lambda of the lambda-return.
    gamma : float, optional
        Discount; ``mdp.gamma`` by default.
    initial : float or array of shape (S,)
        Initial values; V(terminal) is 0 whatever they say.
    max_steps : int
        Cap on the length of a played episode.
    rng : None, int or numpy.random.Generator
        The randomness of the played episodes.

    Returns
    -------
    V : ndarray, shape (S,)
        The estimate of v_pi.
    history : ndarray, shape (episodes + 1, S)
        V before the first episode and after each episode.
    """
    gamma = mdp.gamma if gamma is None else gamma
    V = _start(mdp, initial)
    history = [V.copy()]
    for S, R in _episodes(mdp, pi, episodes, max_steps, rng):
        w = [V.copy()]  # w[h] = w^h_h, the values at the end of horizon h; w[0] = w^h_0
        for h in range(1, len(S)):
            v = [np.nan] + [w[k - 1][S[k]] for k in range(1, h + 1)]  # v[k] = w_{k-1}(S_k)
            w_h = w[0].copy()
            for t in range(h):
                w_h[S[t]] += alpha * (truncated_lambda_return(R, v, t, h, lam, gamma) - w_h[S[t]])
            w.append(w_h)
        V = w[-1]
        history.append(V.copy())
    return V, np.array(history)
