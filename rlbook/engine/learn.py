"""What every learning method shares: its results, its setup, and epsilon-greedy over runs.

The methods of :mod:`rlbook.mc` and :mod:`rlbook.td` keep one table per run (a leading runs
axis, ``Q[run, s, a]``) and use the helpers here to check their common keywords, build their
initial tables, choose actions for all runs at once, and package a frozen result that drops
the runs axis when ``runs=None``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from rlbook import policy as _policy
from rlbook._typing import Discounted, DiscreteSimulator
from rlbook._validation import (
    RNGLike,
    check_count,
    check_gamma,
    check_probability,
    check_runs,
    check_step_size,
    seed_of,
)
from rlbook.engine.episodes import Episodes, Transition, simulator
from rlbook.results import ControlResult, PredictionResult

#: An exploration rate: a number in [0, 1], or a schedule ``epsilon(episode) -> float``.
Epsilon = float | Callable[[np.ndarray], np.ndarray]


@dataclasses.dataclass(frozen=True)
class Setup:
    """The checked common keywords of one call of a learning method."""

    env: DiscreteSimulator
    runs: int
    squeeze: bool
    gamma: float
    rng: np.random.Generator
    seed: int | None
    episodes: int
    max_steps: int | None
    progress: bool = False

    def episodes_loop(self) -> Episodes:
        """A fresh lockstep loop over this call's runs and episodes."""
        return Episodes(
            self.env,
            episodes=self.episodes,
            runs=self.runs,
            max_steps=self.max_steps,
            rng=self.rng,
            progress=self.progress,
        )


def setup(
    env: Any,
    *,
    episodes: int,
    runs: int | None,
    rng: RNGLike,
    gamma: float | None,
    max_steps: int | None,
    progress: bool = False,
) -> Setup:
    """Check the keywords every learning method takes and normalise ``rng`` once.

    Parameters
    ----------
    env : FiniteMDP, batched simulator or gymnasium.Env
        What to learn on (see :func:`rlbook.engine.episodes.simulator`).
    episodes : int
        Episodes per run, >= 1.
    runs : int or None
        Independent runs; None for one run without a runs axis in the result.
    rng : None, int or numpy.random.Generator
        The randomness of the whole call.
    gamma : float or None
        Discount; the environment's own (1 for a gymnasium environment) when None.
    max_steps : int or None
        Cap on an episode's length, a truncation.
    progress : bool
        Show a progress bar of the episodes played.

    Returns
    -------
    Setup
    """
    from rlbook._validation import check_rng

    loop = simulator(env)
    if not isinstance(loop, DiscreteSimulator):
        raise TypeError(
            f"a tabular method needs integer states (a FiniteMDP or a Discrete observation "
            f"space); {type(env).__name__} has continuous states"
        )
    count = check_runs(runs)
    if gamma is None:
        gamma = loop.gamma if isinstance(loop, Discounted) else 1.0
    seed = seed_of(rng)
    return Setup(
        env=loop,
        runs=1 if count is None else count,
        squeeze=count is None,
        gamma=check_gamma(gamma),
        rng=check_rng(rng),
        seed=seed,
        episodes=check_count("episodes", episodes),
        max_steps=None if max_steps is None else check_count("max_steps", max_steps),
        progress=bool(progress),
    )


def initial_table(name: str, initial: Any, shape: tuple[int, ...], runs: int) -> np.ndarray:
    """Initial estimates of ``shape`` (e.g. (S, A)) for every run: a number or an array."""
    value = np.asarray(initial, dtype=float)
    if value.ndim and value.shape != shape:
        raise ValueError(f"{name} must be a number or an array of shape {shape}, got {value.shape}")
    if not np.all(np.isfinite(value)):
        raise ValueError(f"{name} must be finite")
    return np.broadcast_to(value, (runs, *shape)).copy()


def check_alpha(alpha: float, name: str = "alpha") -> float:
    """A step size in (0, 1]."""
    return check_step_size(name, alpha)


def check_epsilon(epsilon: Epsilon) -> Epsilon:
    """A number in [0, 1], or a callable schedule of the episode index (checked when used)."""
    if callable(epsilon):
        return epsilon
    return check_probability("epsilon", epsilon)


def epsilon_at(epsilon: Epsilon, episode: np.ndarray) -> np.ndarray | float:
    """The exploration rate of each run at its current ``episode`` (schedules are called)."""
    if not callable(epsilon):
        return epsilon
    value = np.broadcast_to(np.asarray(epsilon(episode), dtype=float), episode.shape)
    if np.any((value < 0) | (value > 1) | ~np.isfinite(value)):
        raise ValueError(
            f"the epsilon schedule gave {value[(value < 0) | (value > 1)][:3]}, outside [0, 1]"
        )
    return value


def action_mask(env: Any) -> np.ndarray | None:
    """``env.allowed``, or None when every action is allowed everywhere (the fast path)."""
    allowed = np.asarray(env.allowed)
    return None if allowed.all() else allowed


def choose_epsilon_greedy(
    q: np.ndarray, mask: np.ndarray | None, epsilon: np.ndarray | float, rng: np.random.Generator
) -> np.ndarray:
    """A ~ epsilon-greedy over the action values ``q`` (runs, A) of every run's state.

    With probability epsilon (per run) an action drawn uniformly from A(s), else a greedy one,
    ties broken at random (:func:`rlbook.policy.greedy_action`); ``mask`` is A(s) of every
    run (runs, A), or None when all actions are allowed. Random numbers: the greedy ties, one
    uniform per run for the coin, one per exploring run for its action.
    """
    a = _policy.greedy_action(q, mask, rng)
    explore = (rng.random(q.shape[0]) < epsilon).nonzero()[0]
    if explore.size:
        a[explore] = (
            rng.integers(q.shape[1], size=explore.size)
            if mask is None
            else _policy.random_action(mask[explore], rng)
        )
    return a


def epsilon_greedy_actions(
    Q: np.ndarray,
    s: np.ndarray,
    epsilon: np.ndarray | float,
    allowed: np.ndarray | None,
    rng: np.random.Generator,
) -> np.ndarray:
    """A ~ epsilon-greedy(Q[run, s]) for every run: uniform over A(s) with prob. epsilon.

    Greedy ties are broken at random (``rlbook.policy.greedy_action``); ``allowed`` is the
    (S, A) mask of A(s), or None when all actions are allowed.
    """
    q = Table(np.ascontiguousarray(Q)).rows(s)
    return choose_epsilon_greedy(q, None if allowed is None else allowed[s], epsilon, rng)


class Behaviour:
    """The epsilon-greedy behaviour of a control method: ``behave(q, s, episode) -> A``.

    Parameters
    ----------
    epsilon : float or callable
        The exploration rate, or a schedule of the episode index (checked when called).
    allowed : ndarray of bool, shape (S, A), or None
        A(s), or None when every action is allowed everywhere.
    rng : numpy.random.Generator
        The randomness of the choices.
    """

    def __init__(self, epsilon: Epsilon, allowed: np.ndarray | None, rng: np.random.Generator):
        self.epsilon, self.allowed, self.rng = epsilon, allowed, rng

    def mask(self, s: np.ndarray) -> np.ndarray | None:
        """A(s) of every run's state ``s`` (n, A), or None when all actions are allowed."""
        return None if self.allowed is None else self.allowed[s]

    def rate(self, episode: np.ndarray) -> np.ndarray | float:
        """epsilon at each run's ``episode``."""
        return epsilon_at(self.epsilon, episode)

    def __call__(self, q: np.ndarray, s: np.ndarray, episode: np.ndarray) -> np.ndarray:
        """One epsilon-greedy action per row of ``q`` (n, A), the values of states ``s``."""
        return choose_epsilon_greedy(q, self.mask(s), epsilon_at(self.epsilon, episode), self.rng)


def max_value(q: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    """max_a q[i, a] over the allowed actions of each row (``mask`` None: all of them)."""
    if mask is not None:
        q = np.where(mask, q, -np.inf)
    return _policy.row_max(q)[:, 0]


class Table:
    """Per-run tables ``values[run, s, a]``, read and written for every run at once.

    Reading ``values[run, s]`` and ``values[run, s, a]`` with two index arrays is numpy's slow path;
    on a flat view, row ``run * S + s`` (and entry ``(run * S + s) * A + a``) is one
    ``np.take``, several times faster on every step of a lockstep loop.

    Parameters
    ----------
    values : ndarray, shape (runs, S, A), C-contiguous
        The tables; the methods read and write it in place.
    """

    def __init__(self, values: np.ndarray):
        if not values.flags.c_contiguous:
            raise ValueError("Table needs a C-contiguous array")
        self.values = values
        runs, self.n_states, self.n_actions = values.shape
        self.row0 = np.arange(runs) * self.n_states
        self._pick0 = np.arange(runs) * self.n_actions

    def index(self, s: np.ndarray, runs: np.ndarray | None = None) -> np.ndarray:
        """The flat row of state ``s`` of every run (or of ``runs``)."""
        return (self.row0 if runs is None else runs * self.n_states) + s

    def rows(self, s: np.ndarray, runs: np.ndarray | None = None) -> np.ndarray:
        """``values[run, s[run]]`` for every run, or ``values[runs[i], s[i]]``: shape (n, A)."""
        return self.values.reshape(-1, self.n_actions).take(self.index(s, runs), axis=0)

    def get(self, s: np.ndarray, a: np.ndarray, runs: np.ndarray | None = None) -> np.ndarray:
        """``values[run, s, a]`` for every run (or for ``runs``): shape (n,)."""
        return self.values.reshape(-1).take(self.index(s, runs) * self.n_actions + a)

    def add(
        self, s: np.ndarray, a: np.ndarray, x: np.ndarray, runs: np.ndarray | None = None
    ) -> None:
        """``values[run, s, a] += x`` for every run (or for ``runs``, each at most once)."""
        self.values.reshape(-1)[self.index(s, runs) * self.n_actions + a] += x

    def add_rows(self, s: np.ndarray, x: np.ndarray, runs: np.ndarray | None = None) -> None:
        """``values[run, s] += x[run]`` for every run (or for ``runs``), ``x`` of shape (n, A)."""
        self.values.reshape(-1, self.n_actions)[self.index(s, runs)] += x

    def pick_index(self, a: np.ndarray) -> np.ndarray:
        """The flat index of ``q[run, a[run]]`` in rows ``q`` (runs, A) from :meth:`rows`."""
        return self._pick0 + a

    def pick(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``q[run, a[run]]`` of rows ``q`` (runs, A) as returned by :meth:`rows`."""
        return q.reshape(-1)[self._pick0 + a]

    def table(self) -> np.ndarray:
        """The tables, shape (runs, S, A)."""
        return self.values


def next_actions(Q: Table, behave: Behaviour, loop: Episodes, step: Transition) -> tuple:
    """A' ~ behaviour(Q(S', .)) for every run, with Q(S', A') and the A' it was taken at.

    Returns ``(a_next, q_next, a_boot, q)``. A run that goes on acts from S' = ``sim.s`` with
    A' = ``a_next``. A run whose episode was truncated also bootstraps from its last state: it
    draws an action there (``a_boot``, which is ``a_next`` for the other runs) for Q(S', A'),
    and acts from its new start state with ``a_next``. For a terminated episode ``q_next`` is
    a value of the new start state, which the target masks out. ``q`` holds Q(sim.s, .), the
    values ``a_next`` was drawn from (for :func:`first_actions`).
    """
    q = Q.rows(loop.s)
    a_next = behave(q, loop.s, loop.episode)
    q_next, a_boot = Q.pick(q, a_next), a_next
    boot = (step.done & ~step.terminated).nonzero()[0]
    if boot.size:
        s = step.s_next[boot]
        q_boot = Q.rows(s, boot)
        a_boot = a_next.copy()
        a_boot[boot] = behave(q_boot, s, step.episode[boot])
        q_next[boot] = np.take_along_axis(q_boot, a_boot[boot, None], axis=1)[:, 0]
    return a_next, q_next, a_boot, q


def first_actions(
    a: np.ndarray,
    Q: Table,
    behave: Behaviour,
    loop: Episodes,
    step: Transition,
    q_before: np.ndarray,
) -> np.ndarray:
    """``a``, where each run whose episode just ended acts from Q after that episode's updates.

    "Initialize S; choose A from S using the policy derived from Q": the first action of an
    episode sees every update of the episode before it. ``a`` was drawn from ``q_before``
    (the values of ``sim.s`` before this step's updates); a run whose start-state values the
    updates left as they were keeps its action, a draw from the same policy, and the others
    draw again.
    """
    done = step.done.nonzero()[0]
    if done.size:
        s = loop.s[done]
        q = Q.rows(s, done)
        changed = (q != q_before[done]).any(axis=1).nonzero()[0]
        if changed.size:
            runs = done[changed]
            a[runs] = behave(q[changed], s[changed], loop.episode[runs])
    return a


def squeeze(value: Any, setup: Setup) -> Any:
    """Drop the leading runs axis of an array when the call had ``runs=None``."""
    if setup.squeeze and isinstance(value, np.ndarray) and value.ndim:
        return value[0]
    return value


def control_result(method: str, params: dict, Q: np.ndarray, loop: Episodes, s: Setup):
    """Package a control method's tables and its loop's records.

    Parameters
    ----------
    method : str
        The method's name.
    params : dict
        Its hyperparameters.
    Q : ndarray, shape (runs, S, A)
        The learned action values.
    sim : Episodes
        The loop that was played.
    s : Setup
        The call's setup.

    Returns
    -------
    ControlResult
    """
    return ControlResult(
        method=method,
        params=dict(params),
        Q=squeeze(Q, s),
        returns=squeeze(loop.returns, s),
        lengths=squeeze(loop.lengths, s),
        truncated=squeeze(loop.truncated, s),
        allowed=np.asarray(s.env.allowed),
        seed=s.seed,
    )


def prediction_result(
    method: str, params: dict, V: np.ndarray, history: np.ndarray, loop: Episodes, s: Setup
) -> PredictionResult:
    """Package a prediction method's estimates and its loop's records.

    Parameters
    ----------
    method : str
        The method's name.
    params : dict
        Its hyperparameters.
    V : ndarray, shape (runs, S)
        The final estimates.
    history : ndarray, shape (runs, episodes + 1, S)
        The estimates after every episode.
    sim : Episodes
        The loop that was played.
    s : Setup
        The call's setup.

    Returns
    -------
    PredictionResult
    """
    return PredictionResult(
        method=method,
        params=dict(params),
        V=squeeze(V, s),
        history=squeeze(history, s),
        returns=squeeze(loop.returns, s),
        lengths=squeeze(loop.lengths, s),
        seed=s.seed,
    )


def policy_actions(policy: np.ndarray, s: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A ~ pi(. | s) for every run; ``policy`` is (S, A) or one per run (runs, S, A).

    Parameters
    ----------
    policy : ndarray, shape (S, A) or (runs, S, A)
        The policy being evaluated (checked by the caller).
    s : ndarray of int, shape (runs,)
        The runs' states.
    rng : numpy.random.Generator
        The randomness of the draw.

    Returns
    -------
    ndarray of int, shape (runs,)
        One action per run.
    """
    return _policy.sample(policy, s, rng)
