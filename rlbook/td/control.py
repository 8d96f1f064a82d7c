"""One-step TD control: Sarsa (and Sarsa(lambda)), Q-learning, Expected Sarsa, Double Q-learning.

Sections 6.4-6.7 and 12.7. Every method plays ``episodes`` episodes in each of ``runs``
independent runs, all in lockstep (:class:`rlbook.engine.episodes.Episodes`), with one Q table per
run (``Q[run, s, a]``). The update rule of each method is the few lines inside its loop;
termination is the mask ``~step.terminated`` in the target, never a branch, and a truncated
episode (``max_steps``) still bootstraps from its last state. Greedy ties are broken at
random. Every hyperparameter (alpha, epsilon, lam, gamma) may be one value per run, an array of
shape (runs,), so a parameter study is one call; the update rules then read ``alpha`` of each
run.

These functions are re-exported by :mod:`rlbook.td`; use them as ``rl.td.sarsa``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from rlbook._api import takes_per_run
from rlbook._docs import shared_docs
from rlbook._validation import RNGLike
from rlbook.engine import learn as _learn
from rlbook.engine.episodes import Episodes
from rlbook.engine.learn import Behaviour, Epsilon, Table
from rlbook.engine.traces import TRACES, TracedTable, check_trace
from rlbook.policy import greedy_action
from rlbook.results import ControlResult, DoubleQResult

__all__ = ["TRACES", "DoubleQResult", "double_q_learning", "expected_sarsa", "q_learning", "sarsa"]

#: The value of S' under a target policy: ``backup(Q(S', .), A(S'), epsilon) -> (runs,)``.
Backup = Callable[[np.ndarray, np.ndarray | None, np.ndarray | float], np.ndarray]


# ---------------------------------------------------------------------- Sarsa
@shared_docs
@takes_per_run("alpha", "epsilon", "lam", "gamma")
def sarsa(
    env: Any,
    *,
    episodes: int = 500,
    alpha: float | np.ndarray = 0.5,
    epsilon: Epsilon = 0.1,
    lam: float | np.ndarray = 0.0,
    trace: str = "replacing",
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> ControlResult:
    """Sarsa, on-policy TD control (section 6.4), and Sarsa(lambda) at lam > 0 (12.7).

    With A' ~ epsilon-greedy(Q) at S',

        delta = R + gamma Q(S', A') - Q(S, A)        (Q(S', .) = 0 if S' is terminal)
        Q(S, A) <- Q(S, A) + alpha delta                               (lam = 0)

    and with eligibility traces (lam > 0), decayed z <- gamma lam z, then z(S, A) bumped
    (accumulating: + 1; replacing: = 1; dutch: (1 - alpha) z(S, A) + 1), and
    Q <- Q + alpha delta z for every pair. Traces start at 0 in every episode. (The traces
    are kept scaled, so that a step costs a few numbers per run however large S x A is:
    see :mod:`rlbook.engine.traces`.)

    Parameters
    ----------
    {env}
    {episodes}
    {alpha}
    epsilon : float, array of shape (runs,) or callable
        Exploration rate in [0, 1], or a schedule ``epsilon(episode) -> rate``.
    lam : float or array of shape (runs,)
        Trace decay lambda in [0, 1]; 0 is one-step Sarsa.
    trace : {"accumulating", "replacing", "dutch"}
        The kind of eligibility trace (used when lam > 0).
    {gamma}
    initial : float or array of shape (S, A)
        Initial action values (optimistic values encourage exploration).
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
    >>> result = rl.td.sarsa(rl.envs.make("gridworld"), episodes=200, alpha=0.5, rng=0)
    >>> result.Q.shape, result.returns.shape
    ((16, 4), (200,))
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
    traces = bool(np.any(lam > 0))
    Q, loop = _sarsa(
        setup, alpha=alpha, epsilon=epsilon, lam=lam, trace=trace, initial=initial, traces=traces
    )
    params = {"alpha": alpha, "epsilon": epsilon, "lam": lam, "trace": trace, "gamma": setup.gamma}
    return _learn.control_result("sarsa", params, Q, loop, setup)


def _sarsa(
    setup: _learn.Setup,
    *,
    alpha: float | np.ndarray,
    epsilon: Epsilon,
    lam: float | np.ndarray,
    trace: str,
    initial: Any,
    traces: bool,
) -> tuple[np.ndarray, Episodes]:
    """The loop of :func:`sarsa`, with eligibility traces when ``traces`` is True.

    ``traces`` is lam > 0 (in some run) in the public function; the update with traces at
    lam = 0 gives one-step Sarsa's numbers.
    """
    env, gamma, rng = setup.env, setup.gamma, setup.rng
    Q0 = _learn.initial_table("initial", initial, (env.n_states, env.n_actions), setup.runs)
    Q = TracedTable(Q0) if traces else Table(Q0)
    behave = Behaviour(epsilon, _learn.action_mask(env), rng)
    loop = setup.episodes_loop()
    dropping = None if isinstance(Q, TracedTable) else _learn.Dropping(loop, Q, behave)
    a = behave(Q.rows(loop.s), loop.s, loop.episode)  # A ~ epsilon-greedy(Q) at S
    while loop.running:
        step = loop.step(a)  # take A, observe R, S' (for every run at once)
        S, A, R = step.s, step.a, step.r
        a_next, q_next, _, q = _learn.next_actions(Q, behave, loop, step)  # A', Q(S', A')
        target = R + gamma * ~step.terminated * q_next  # Q(S', .) = 0 if S' is terminal
        delta = target - Q.get(S, A)
        delta *= step.active  # runs that have played all their episodes learn nothing
        if isinstance(Q, TracedTable):  # with eligibility traces (traces, lam > 0)
            Q.decay(gamma * lam)  # z <- gamma lam z
            Q.visit(S, A, trace, alpha)  # z(S, A) <- bump(z(S, A)): engine.traces.bump
            Q.update(alpha * delta)  # Q <- Q + alpha delta z, for every pair
            Q.clear(step.done)  # traces start at 0 in every episode
        else:
            Q.add(S, A, alpha * delta)  # Q(S, A) <- Q(S, A) + alpha delta
        a = _learn.first_actions(a_next, Q, behave, loop, step, q)  # S <- S'; A <- A'
        Q, kept = (Q, None) if dropping is None else dropping.drop(Q)  # runs done: not stepped
        if kept is not None:
            a, alpha, gamma = (_learn.keep_runs(x, kept) for x in (a, alpha, gamma))
    return (Q.table() if dropping is None else dropping.table(Q)), loop


# ---------------------------------------------------------------------- Q-learning, Expected Sarsa
def _off_policy_control(
    env: Any,
    backup: Backup,
    name: str,
    *,
    episodes: int,
    alpha: float | np.ndarray,
    epsilon: Epsilon,
    gamma: float | np.ndarray | None,
    initial: float | np.ndarray,
    max_steps: int | None,
    runs: int | None,
    rng: RNGLike,
    progress: bool,
) -> ControlResult:
    """The loop shared by Q-learning and Expected Sarsa: behave epsilon-greedily, back up S'.

    ``backup(Q(S', .), A(S'), epsilon) -> (runs,)`` is the value of S' under the target policy.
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
    alpha, epsilon = setup.step_size("alpha", alpha), setup.epsilon(epsilon)
    gamma, rng, env = setup.gamma, setup.rng, setup.env
    Q = Table(_learn.initial_table("initial", initial, (env.n_states, env.n_actions), setup.runs))
    behave = Behaviour(epsilon, _learn.action_mask(env), rng)
    loop = setup.episodes_loop()
    params = {"alpha": alpha, "epsilon": epsilon, "gamma": gamma}
    dropping = _learn.Dropping(loop, Q, behave)
    while loop.running:
        q = Q.rows(loop.s)  # Q(S, .)
        a = behave(q, loop.s, loop.episode)  # A ~ epsilon-greedy(Q) at S
        step = loop.step(a)  # take A, observe R, S'
        S, A, R, S_next = step.s, step.a, step.r, step.s_next
        v_next = backup(Q.rows(S_next), behave.mask(S_next), behave.rate(step.episode))
        target = R + gamma * ~step.terminated * v_next  # v_next: max_a Q(S', a), or E_pi Q(S', .)
        delta = target - Q.pick(q, a)
        Q.add(S, A, alpha * delta * step.active)  # Q(S, A) <- Q(S, A) + alpha delta
        Q, kept = dropping.drop(Q)  # the finished runs are no longer stepped
        if kept is not None:
            alpha, gamma = _learn.keep_runs(alpha, kept), _learn.keep_runs(gamma, kept)
    return _learn.control_result(name, params, dropping.table(Q), loop, setup)


def _max_value(q: np.ndarray, mask: np.ndarray | None, epsilon: np.ndarray | float) -> np.ndarray:
    """max_a q(a) over A(S'): the value of S' under the greedy target policy (Q-learning)."""
    return _learn.max_value(q, mask)


def _expected_value(
    q: np.ndarray, mask: np.ndarray | None, epsilon: np.ndarray | float
) -> np.ndarray:
    """sum_a pi(a | S') q(a) for the epsilon-greedy pi: (1 - eps) max_a q + eps mean_A(S') q."""
    A = q.shape[1]
    if mask is None:
        mean = q @ np.full(A, 1.0 / A)
    else:
        mean = np.where(mask, q, 0.0) @ np.ones(A) / (mask @ np.ones(A))
    return (1.0 - epsilon) * _learn.max_value(q, mask) + epsilon * mean


@shared_docs
@takes_per_run("alpha", "epsilon", "gamma")
def q_learning(
    env: Any,
    *,
    episodes: int = 500,
    alpha: float | np.ndarray = 0.5,
    epsilon: Epsilon = 0.1,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> ControlResult:
    """Q-learning, off-policy TD control (section 6.5).

        Q(S, A) <- Q(S, A) + alpha [R + gamma max_a Q(S', a) - Q(S, A)]

    behaving epsilon-greedily with respect to Q (Q(S', .) = 0 if S' is terminal).

    Parameters
    ----------
    {env}
    {episodes}
    {alpha}
    epsilon : float, array of shape (runs,) or callable
        Exploration rate of the behaviour policy in [0, 1], or a schedule of the episode.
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
    """
    return _off_policy_control(
        env,
        _max_value,
        "q_learning",
        episodes=episodes,
        alpha=alpha,
        epsilon=epsilon,
        gamma=gamma,
        initial=initial,
        max_steps=max_steps,
        runs=runs,
        rng=rng,
        progress=progress,
    )


@shared_docs
@takes_per_run("alpha", "epsilon", "gamma")
def expected_sarsa(
    env: Any,
    *,
    episodes: int = 500,
    alpha: float | np.ndarray = 0.5,
    epsilon: Epsilon = 0.1,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> ControlResult:
    """Expected Sarsa (section 6.6): the expectation over the epsilon-greedy policy at S'.

        Q(S, A) <- Q(S, A) + alpha [R + gamma sum_a pi(a | S') Q(S', a) - Q(S, A)]

    Parameters
    ----------
    {env}
    {episodes}
    {alpha}
    epsilon : float, array of shape (runs,) or callable
        Exploration rate in [0, 1] of the behaviour and target policy, or a schedule.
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
    """
    return _off_policy_control(
        env,
        _expected_value,
        "expected_sarsa",
        episodes=episodes,
        alpha=alpha,
        epsilon=epsilon,
        gamma=gamma,
        initial=initial,
        max_steps=max_steps,
        runs=runs,
        rng=rng,
        progress=progress,
    )


# ---------------------------------------------------------------------- Double Q-learning


@shared_docs
@takes_per_run("alpha", "epsilon", "gamma")
def double_q_learning(
    env: Any,
    *,
    episodes: int = 500,
    alpha: float | np.ndarray = 0.5,
    epsilon: Epsilon = 0.1,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> DoubleQResult:
    """Double Q-learning (section 6.7): two estimates, one picks the action, the other values it.

    Behaving epsilon-greedily with respect to Q1 + Q2, with probability 1/2

        Q1(S, A) <- Q1(S, A) + alpha [R + gamma Q2(S', argmax_a Q1(S', a)) - Q1(S, A)]

    and otherwise the same with Q1 and Q2 swapped (Q(S', .) = 0 if S' is terminal). Taking the
    maximising action from one estimate and its value from the other removes the
    maximization bias of Q-learning (Example 6.7, Figure 6.5).

    Parameters
    ----------
    {env}
    {episodes}
    {alpha}
    epsilon : float, array of shape (runs,) or callable
        Exploration rate of the behaviour policy in [0, 1], or a schedule of the episode.
    {gamma}
    initial : float or array of shape (S, A)
        Initial action values of both tables.
    {max_steps}
    {runs}
    {rng}
    {progress}

    Returns
    -------
    DoubleQResult
        ``Q`` = (Q1 + Q2) / 2 (its ``V`` and greedy ``policy``), ``Q1`` and ``Q2``, per-episode
        ``returns`` and ``lengths``.

    Examples
    --------
    >>> import rlbook as rl
    >>> result = rl.td.double_q_learning(rl.envs.make("maximization-bias"), episodes=100,
    ...                                  alpha=0.1, runs=5, rng=0)
    >>> result.Q1.shape, result.Q.shape
    ((5, 3, 10), (5, 3, 10))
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
    alpha, epsilon = setup.step_size("alpha", alpha), setup.epsilon(epsilon)
    gamma, rng, env = setup.gamma, setup.rng, setup.env
    Q0 = _learn.initial_table("initial", initial, (env.n_states, env.n_actions), setup.runs)
    Q12 = Table(np.concatenate([Q0, Q0]))  # the tables of run i: Q1 at row i, Q2 at runs + i
    behave = Behaviour(epsilon, _learn.action_mask(env), rng)
    loop = setup.episodes_loop()
    one, two = loop.run, loop.run + setup.runs
    while loop.running:
        a = behave(Q12.rows(loop.s, one) + Q12.rows(loop.s, two), loop.s, loop.episode)
        step = loop.step(a)
        update_one = rng.random(setup.runs) < 0.5  # which estimate learns: Q1 with probability 1/2
        this, other = np.where(update_one, one, two), np.where(update_one, two, one)
        S, A, R, S_next = step.s, step.a, step.r, step.s_next
        a_star = greedy_action(Q12.rows(S_next, this), behave.mask(S_next), rng)  # argmax Q1(S')
        target = R + gamma * ~step.terminated * Q12.get(S_next, a_star, other)  # ... Q2(S', a*)
        delta = target - Q12.get(S, A, this)
        Q12.add(S, A, alpha * delta * step.active, this)  # Q1(S, A) += alpha delta, or Q2
    Q1, Q2 = Q12.table()[one], Q12.table()[two]
    params = {"alpha": alpha, "epsilon": epsilon, "gamma": gamma}
    result = _learn.control_result("double_q_learning", params, (Q1 + Q2) / 2, loop, setup)
    return DoubleQResult(**vars(result), Q1=_learn.squeeze(Q1, setup), Q2=_learn.squeeze(Q2, setup))
