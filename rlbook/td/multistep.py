"""Multi-step TD control: n-step Sarsa (section 7.2) and Watkins's Q(lambda) (section 12.10).

Like the one-step methods of :mod:`rlbook.td.control`, both play ``episodes`` episodes in
each of ``runs`` independent runs in lockstep, with one Q table per run, and a truncated
episode (``max_steps``) bootstraps from its last state. Every hyperparameter (n, alpha,
epsilon, lam, gamma) may be one value per run, an array of shape (runs,).

These functions are re-exported by :mod:`rlbook.td`; use them as ``rl.td.n_step_sarsa``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rlbook._api import takes_per_run
from rlbook._docs import shared_docs
from rlbook._validation import RNGLike, as_column, take_runs
from rlbook.engine import learn as _learn
from rlbook.engine.episodes import Transition
from rlbook.engine.learn import Behaviour, Epsilon, Table
from rlbook.engine.traces import TracedTable, check_trace
from rlbook.results import ControlResult

__all__ = ["n_step_sarsa", "q_lambda"]


# ---------------------------------------------------------------------- n-step Sarsa
class _Window:
    """The last n + 1 values of a quantity x_t of every run, x_t at column t mod (n + 1)."""

    def __init__(self, runs: int, n: int, dtype: Any):
        self.x = np.zeros((runs, n + 1), dtype)
        self.width = n + 1
        self.row0 = np.arange(runs) * self.width

    def keep(self, slots: np.ndarray) -> None:
        """Keep only the runs at ``slots`` (after the loop dropped its finished runs)."""
        self.x = self.x[slots]
        self.row0 = np.arange(slots.size) * self.width

    def base(self, runs: np.ndarray | None) -> np.ndarray:
        """The flat index of column 0 of every run (or of ``runs``)."""
        return self.row0 if runs is None else runs * self.width

    def put(self, t: np.ndarray, value: np.ndarray) -> None:
        """x_t <- value in every run, at that run's own time ``t``."""
        self.x.reshape(-1)[self.row0 + t % self.width] = value

    def at(self, t: np.ndarray, runs: np.ndarray | None = None) -> np.ndarray:
        """x_t of every run (or of ``runs``)."""
        return self.x.reshape(-1).take(self.base(runs) + t % self.width)

    def span(self, t: np.ndarray, m: int, runs: np.ndarray | None = None) -> np.ndarray:
        """x_t, ..., x_{t+m-1} of every run (or of ``runs``): shape (n, m)."""
        columns = (t[:, None] + np.arange(m)) % self.width
        return self.x.reshape(-1).take(self.base(runs)[:, None] + columns)


@shared_docs
@takes_per_run("n", "alpha", "epsilon", "gamma")
def n_step_sarsa(
    env: Any,
    *,
    episodes: int = 500,
    n: int | np.ndarray = 4,
    alpha: float | np.ndarray = 0.5,
    epsilon: Epsilon = 0.1,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> ControlResult:
    """n-step Sarsa, on-policy TD control with n-step returns (section 7.2).

    At time t, with tau = t - n + 1 the time whose estimate is updated and A ~
    epsilon-greedy(Q) as in Sarsa,

        G = sum_{i=tau+1}^{min(tau+n, T)} gamma^(i-tau-1) R_i + gamma^n Q(S_{tau+n}, A_{tau+n})
        Q(S_tau, A_tau) <- Q(S_tau, A_tau) + alpha [G - Q(S_tau, A_tau)]

    (the last term of G only if tau + n < T). When an episode ends, the updates still pending
    for tau = T - n + 1 .. T - 1 are made, in that order, before the run's next episode
    starts, and that episode's first action is chosen from the updated Q. A truncated episode
    (``max_steps``) bootstraps these targets from Q(S_T, A) with A drawn at its last state
    S_T. n = 1 is Sarsa: with the same ``rng`` it gives :func:`rlbook.td.sarsa`'s Q exactly.

    The states, actions and rewards of the last n + 1 steps of every run live in circular
    buffers of shape (runs, n + 1), indexed by each run's own time t (with n per run, the
    largest n + 1 steps, of which each run weighs its own last n).

    Parameters
    ----------
    {env}
    {episodes}
    n : int or array of int, shape (runs,)
        The number of steps of the return, >= 1 (1 is Sarsa).
    {alpha}
    epsilon : float, array of shape (runs,) or callable
        Exploration rate in [0, 1], or a schedule ``epsilon(episode) -> rate``.
    {gamma}
    initial : float or array of shape (S, A)
        Initial action values.
    {max_steps}
    {runs}
    {rng}
    {progress}

    Returns
    -------
    ControlResult
        ``Q``, per-episode ``returns`` and ``lengths``; ``V`` and ``policy`` as properties.

    Examples
    --------
    >>> import rlbook as rl
    >>> result = rl.td.n_step_sarsa(rl.envs.make("windy-gridworld"), episodes=100, n=4,
    ...                             alpha=0.5, runs=3, rng=0)
    >>> result.Q.shape, bool(result.lengths[:, -10:].mean() < result.lengths[:, :10].mean())
    ((3, 70, 4), True)
    """
    setup = _learn.setup(
        env,
        episodes=episodes,
        runs=runs,
        rng=rng,
        gamma=gamma,
        max_steps=max_steps,
        progress=progress,
    )
    n, alpha = setup.count("n", n), setup.step_size("alpha", alpha)
    epsilon = setup.epsilon(epsilon)
    env, rng = setup.env, setup.rng
    Q = Table(_learn.initial_table("initial", initial, (env.n_states, env.n_actions), setup.runs))
    behave = Behaviour(epsilon, _learn.action_mask(env), rng)
    loop = setup.episodes_loop()
    gamma, n_ = _learn.same_for_all(setup.gamma), _learn.same_for_all(n)  # shared: one vector
    N = int(np.max(n_))  # the windows hold the last N + 1 steps, N the largest n
    S, A, R = (_Window(setup.runs, N, dtype) for dtype in (np.int64, np.int64, float))
    powers = _powers(gamma, n_, N)  # gamma^0, ..., gamma^N (0 past each run's own n)
    discount, gamma_n = powers[..., :N], _gamma_power(gamma, n_)
    params = {"n": n, "alpha": alpha, "epsilon": epsilon, "gamma": setup.gamma}
    dropping = _learn.Dropping(loop, Q, behave)
    a = behave(Q.rows(loop.s), loop.s, loop.episode)
    while loop.running:
        step = loop.step(a)
        S.put(step.t, step.s)  # S_t, A_t and R_{t+1}
        A.put(step.t, step.a)
        R.put(step.t + 1, step.r)
        a_next, q_next, a_boot, q = _learn.next_actions(Q, behave, loop, step)
        tau = step.t - n_ + 1
        G = _learn.weighted_sums(R.span(tau + 1, N), discount)
        G += gamma_n * ~step.terminated * q_next  # + gamma^n Q(S_tau+n, A_tau+n)
        s_tau, a_tau = S.at(tau), A.at(tau)
        delta = G - Q.get(s_tau, a_tau)
        delta *= step.active & (tau >= 0)
        Q.add(s_tau, a_tau, alpha * delta)
        if N > 1:
            _finish_episodes(
                Q, S, A, R, step, a_boot, n=n_, alpha=alpha, gamma=gamma, powers=powers
            )
        a = _learn.first_actions(a_next, Q, behave, loop, step, q)
        Q, kept = dropping.drop(Q)  # the finished runs are no longer stepped
        if kept is not None:
            a, n_, alpha, gamma, gamma_n = (
                _learn.keep_runs(x, kept) for x in (a, n_, alpha, gamma, gamma_n)
            )
            if powers.ndim == 2:  # one row of weights per run
                powers = powers[kept]
                discount = powers[..., :N]
            for window in (S, A, R):
                window.keep(kept)
    return _learn.control_result("n_step_sarsa", params, dropping.table(Q), loop, setup)


def _powers(gamma: Any, n: Any, N: int) -> np.ndarray:
    """gamma^0, ..., gamma^N, and 0 from gamma^n on: one row per run unless all share n, gamma.

    The weights of the rewards of an n-step return (the first n of them), for N >= n.
    """
    k = np.arange(N + 1)
    return np.where(k < as_column(n), as_column(gamma) ** k, 0.0)


def _gamma_power(gamma: Any, m: Any) -> Any:
    """gamma^m, computed as in :func:`_powers` when either is one per run."""
    if np.ndim(gamma) == 0 and np.ndim(m) == 0:
        return gamma**m
    return np.asarray(gamma, dtype=float) ** np.asarray(m)


def _finish_episodes(
    Q: Table,
    S: _Window,
    A: _Window,
    R: _Window,
    step: Transition,
    a_boot: np.ndarray,
    *,
    n: Any,
    alpha: Any,
    gamma: Any,
    powers: np.ndarray,
) -> None:
    """The n - 1 updates still pending when an episode ends at T, for tau = T - n + 1 .. T - 1.

    Each is vectorised over the runs whose episode ended; their G has m = T - tau rewards,
    plus gamma^m Q(S_T, A) when the episode was truncated rather than terminated. With n per
    run, the update with m rewards is made by the runs whose n is larger than m.
    """
    runs = step.done.nonzero()[0]
    if not runs.size:
        return
    T = step.t[runs] + 1
    truncated = ~step.terminated[runs]
    s_T, a_T = step.s_next[runs], a_boot[runs]
    n, gamma, alpha = (take_runs(x, runs) for x in (n, gamma, alpha))
    weights = powers if powers.ndim == 1 else powers[runs]
    for m in range(int(np.max(n)) - 1, 0, -1):  # tau = T - m: R_{tau+1} .. R_T, m rewards
        tau = T - m
        G = _learn.weighted_sums(R.span(tau + 1, m, runs), weights[..., :m])
        G += _gamma_power(gamma, m) * truncated * Q.get(s_T, a_T, runs)
        s_tau, a_tau = S.at(tau, runs), A.at(tau, runs)
        delta = (G - Q.get(s_tau, a_tau, runs)) * ((tau >= 0) & (m < n))  # shorter than n
        Q.add(s_tau, a_tau, alpha * delta, runs)


# ---------------------------------------------------------------------- Watkins's Q(lambda)
@shared_docs
@takes_per_run("alpha", "epsilon", "lam", "gamma")
def q_lambda(
    env: Any,
    *,
    episodes: int = 500,
    alpha: float | np.ndarray = 0.5,
    epsilon: Epsilon = 0.1,
    lam: float | np.ndarray = 0.9,
    trace: str = "replacing",
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> ControlResult:
    """Watkins's Q(lambda) (section 12.10): Q-learning with traces cut at exploratory actions.

    Behaving epsilon-greedily with respect to Q, every step

        delta = R + gamma max_a Q(S', a) - Q(S, A)        (Q(S', .) = 0 if S' is terminal)
        z <- gamma lam z;   z(S, A) bumped (replacing: 1; accumulating: + 1; dutch)
        Q <- Q + alpha delta z                            (every pair)

    and every trace of a run is set to 0 when it takes an exploratory action, one that is not
    greedy for Q(S, .) (an action that ties for the maximum is greedy): the backed-up return
    follows the greedy target policy only as long as the behaviour does. Traces start at 0
    in every episode. As in Q-learning, the next action is chosen after the update of Q; the
    cut is decided with that same Q. lam = 0 is Q-learning: with the same ``rng`` it gives
    :func:`rlbook.td.q_learning`'s Q exactly. (The traces are kept scaled, so a step costs a
    few numbers per run: see :mod:`rlbook.engine.traces`.)

    Parameters
    ----------
    {env}
    {episodes}
    {alpha}
    epsilon : float, array of shape (runs,) or callable
        Exploration rate of the behaviour policy in [0, 1], or a schedule of the episode.
    lam : float or array of shape (runs,)
        Trace decay lambda in [0, 1]; 0 is Q-learning.
    trace : {"replacing", "accumulating", "dutch"}
        The kind of eligibility trace.
    {gamma}
    initial : float or array of shape (S, A)
        Initial action values.
    {max_steps}
    {runs}
    {rng}
    {progress}

    Returns
    -------
    ControlResult
        ``Q``, per-episode ``returns`` and ``lengths``; ``V`` and ``policy`` as properties.

    Examples
    --------
    >>> import rlbook as rl
    >>> result = rl.td.q_lambda(rl.envs.make("gridworld"), episodes=50, lam=0.8, rng=0)
    >>> result.Q.shape
    (16, 4)
    """
    setup = _learn.setup(
        env,
        episodes=episodes,
        runs=runs,
        rng=rng,
        gamma=gamma,
        max_steps=max_steps,
        progress=progress,
    )
    alpha, lam = setup.step_size("alpha", alpha), setup.probability("lam", lam)
    epsilon, trace = setup.epsilon(epsilon), check_trace(trace)
    env, gamma, rng = setup.env, setup.gamma, setup.rng
    Q0 = _learn.initial_table("initial", initial, (env.n_states, env.n_actions), setup.runs)
    Q = TracedTable(Q0)
    behave = Behaviour(epsilon, _learn.action_mask(env), rng)
    loop = setup.episodes_loop()
    while loop.running:
        q = Q.rows(loop.s)
        a = behave(q, loop.s, loop.episode)
        q_sa = Q.pick(q, a)
        Q.clear(q_sa < _learn.max_value(q, behave.mask(loop.s)))  # exploratory: z <- 0
        step = loop.step(a)
        target = _learn.max_value(Q.rows(step.s_next), behave.mask(step.s_next))
        delta = step.r + gamma * ~step.terminated * target - q_sa
        delta *= step.active
        Q.decay(gamma * lam)  # z <- gamma lam z
        Q.visit(step.s, step.a, trace, alpha)  # z(S, A) <- 1 (replacing), z(S, A) + 1, ...
        Q.update(alpha * delta)  # Q <- Q + alpha delta z, for every pair
        Q.clear(step.done)  # traces start at 0 in every episode
    params = {"alpha": alpha, "epsilon": epsilon, "lam": lam, "trace": trace, "gamma": gamma}
    return _learn.control_result("q_lambda", params, Q.table(), loop, setup)
