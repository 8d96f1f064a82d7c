"""What the TD prediction methods share: their lockstep loop and two vectorised recurrences.

:class:`PredictionLoop` draws A ~ pi(S) for every run, steps the lockstep loop, and keeps the
value tables and their per-episode history; :func:`backward_sum` (and
:func:`backward_sum_segments`, its form for episodes laid end to end) and
:func:`apply_in_order` are the pieces that let the methods which look at a whole stretch of
an episode (n-step TD, the lambda-return) do it for all the runs whose episode just ended at
once.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rlbook._validation import RNGLike
from rlbook.engine import learn as _learn
from rlbook.engine.episodes import Transition
from rlbook.policy import check_policy
from rlbook.results import PredictionResult


class PredictionLoop:
    """The lockstep loop of a prediction method: A ~ pi(S) for every run, V and its history.

    Parameters
    ----------
    env : FiniteMDP, batched simulator or gymnasium.Env
        The environment.
    policy : array, shape (S, A)
        The policy to evaluate.
    episodes : int
        Episodes per run.
    gamma : float, array of shape (runs,), or None
        Discount (of each run); the environment's own when None.
    initial : float or array of shape (S,)
        Initial state values; V is 0 at terminal states.
    max_steps : int or None
        Cap on an episode's length (a truncation).
    runs : int or None
        Independent runs; None for one run without a runs axis in the result.
    rng : None, int or numpy.random.Generator
        The randomness of the whole call.
    progress : bool
        Show a progress bar of the episodes played.

    Attributes
    ----------
    V : ndarray, shape (runs, S)
        The estimates, updated in place by the method.
    history : ndarray, shape (runs, episodes + 1, S)
        ``V`` before any episode, then after each of every run's episodes.
    run : ndarray of int
        ``arange(runs)``, for indexing ``V[run, s]``.
    gamma : float or ndarray, shape (runs,)
        The discount in use (of each run).
    """

    def __init__(
        self,
        env: Any,
        policy: Any,
        *,
        episodes: int,
        gamma: float | np.ndarray | None,
        initial: Any,
        max_steps: int | None,
        runs: int | None,
        rng: RNGLike,
        progress: bool = False,
    ):
        self.setup = _learn.setup(
            env,
            episodes=episodes,
            runs=runs,
            rng=rng,
            gamma=gamma,
            max_steps=max_steps,
            progress=progress,
        )
        self.env = self.setup.env
        self.policy = check_policy(self.env, policy)
        self._cumulative = np.cumsum(self.policy, axis=-1)  # pi is fixed: its sums made once
        self.gamma = self.setup.gamma
        self.V = _learn.initial_table("initial", initial, (self.env.n_states,), self.setup.runs)
        terminal = getattr(self.env, "terminal", None)  # V(terminal) = 0, as in rlbook.dp
        if terminal is not None:
            self.V[:, np.asarray(terminal, dtype=bool)] = 0.0
        self.history = np.empty((self.setup.runs, self.setup.episodes + 1, self.env.n_states))
        self.history[:, 0] = self.V
        self.lockstep = self.setup.episodes_loop()
        self.run = self.lockstep.run
        self._V_all = self.V  # every run's values: V is the rows of the runs still stepped
        self._ids = self.lockstep.ids
        self.kept: np.ndarray | None = None  # the slots the last compact() kept

    @property
    def running(self) -> bool:
        """Whether any run has episodes left to play."""
        return self.lockstep.running

    def step(self) -> Any:
        """Draw A ~ pi(. | S) in every run and take one lockstep step.

        Returns
        -------
        Transition
            The step of every run (see :class:`rlbook.engine.episodes.Transition`).
        """
        return self.lockstep.step(
            _learn.policy_actions(
                self.policy, self.lockstep.s, self.setup.rng, cumulative=self._cumulative
            )
        )

    def record(self, step: Transition) -> None:
        """Write ``V`` into ``history`` for the runs whose episode ended at ``step``.

        Parameters
        ----------
        step : Transition
            The step just taken and learned from.
        """
        if step.done.any():
            runs = self.lockstep.ids[step.done]
            self.history[runs, step.episode[step.done] + 1] = self.V[step.done]

    def compact(self) -> bool:
        """Stop stepping the finished runs once half of them are (:meth:`Episodes.drop_finished`).

        Call it after :meth:`record`. When it returns True, ``V``, ``run`` and ``gamma`` hold
        only the runs still playing, and the method must slice its own per-run
        state (traces, buffers, per-run hyperparameters) with :meth:`keep`.

        Returns
        -------
        bool
            Whether runs were dropped.
        """
        keep = self.lockstep.drop_finished()
        if keep is None:
            return False
        self._V_all[self._ids] = self.V  # the finished runs' final values
        self._ids = self.lockstep.ids
        self.V = self.V[keep]
        self.run = self.lockstep.run
        self.gamma = self.keep(self.gamma)  # the policy (S, A) is the same for every run
        self.kept = keep
        return True

    def keep(self, value: Any) -> Any:
        """A per-run value (an array with a leading runs axis) cut to the runs kept; a number as is.

        Parameters
        ----------
        value : number or ndarray
            A hyperparameter as :meth:`Setup.per_run` gives it (one number, or one per run),
            or per-run state of shape (runs, ...).

        Returns
        -------
        number or ndarray
            ``value[kept]``, or ``value`` itself when it is one number.
        """
        return value if self.kept is None else _learn.keep_runs(value, self.kept)

    def result(self, method: str, params: dict) -> PredictionResult:
        """Package the estimates and the loop's records.

        Parameters
        ----------
        method : str
            The method's name.
        params : dict
            Its hyperparameters (the discount is added).

        Returns
        -------
        PredictionResult
        """
        self._V_all[self._ids] = self.V
        params = {**params, "gamma": self.setup.gamma}
        return _learn.prediction_result(
            method, params, self._V_all, self.history, self.lockstep, self.setup
        )


class Entries:
    """One entry of a per-run table for every run: ``Entries(V)[s]`` is ``V[run, s[run]]``.

    Reads and writes go through a flat view of the table at ``run * S + s``: one ``take`` (or
    one assignment), several times cheaper than indexing with two arrays on every step of a
    lockstep loop, with the same numbers. ``E[s] += x`` adds ``x`` to each run's entry.

    Parameters
    ----------
    table : ndarray, shape (runs, S), C-contiguous
        The table (``V``, or traces ``z``), changed in place by writes.

    Examples
    --------
    >>> V = np.zeros((2, 3))
    >>> V_at = Entries(V)
    >>> V_at[np.array([2, 0])] += 1.0
    >>> V.tolist()
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]
    """

    def __init__(self, table: np.ndarray):
        if table.ndim != 2 or not table.flags.c_contiguous:
            raise ValueError("Entries needs a C-contiguous (runs, S) array")
        self.flat = table.reshape(-1)
        self.row0 = np.arange(table.shape[0]) * table.shape[1]

    def __getitem__(self, s: np.ndarray) -> np.ndarray:
        """``table[run, s[run]]`` of every run (a copy)."""
        return self.flat.take(self.row0 + s)

    def __setitem__(self, s: np.ndarray, value: Any) -> None:
        """``table[run, s[run]] = value[run]`` for every run."""
        self.flat[self.row0 + s] = value


def quiet() -> np.errstate:
    """Diverging values become inf and nan as data, without RuntimeWarnings.

    Returns
    -------
    numpy.errstate
        A context manager that ignores overflow and invalid operations.
    """
    return np.errstate(over="ignore", invalid="ignore")


def backward_sum(c: np.ndarray, beta: float | np.ndarray) -> np.ndarray:
    """y_t = c_t + beta y_{t+1} along the last axis, with y = 0 past the end.

    Computed by doubling (log2 of the length passes over the array, each vectorised over
    every row): after the pass with offset d, y_t holds the sum of beta^j c_{t+j} for j < 2d.
    This is how the lambda-return G^lambda_t = c_t + gamma lam G^lambda_{t+1} and the tail of
    n-step returns are computed for all the runs whose episode just ended, at once. The
    factors beta^d are made by squaring (beta^2d = beta^d beta^d), the same multiplications
    whether beta is one number or one per row.

    Parameters
    ----------
    c : ndarray, shape (..., T)
        The terms c_t.
    beta : float or ndarray of shape (..., 1)
        The factor (of each row), in [0, 1].

    Returns
    -------
    ndarray, shape (..., T)
        The discounted sums y_t.

    Examples
    --------
    >>> backward_sum(np.array([1.0, 1.0, 1.0]), 0.5).tolist()
    [1.75, 1.5, 1.0]
    """
    y = np.array(c, dtype=float)
    d, beta_d = 1, beta
    while d < y.shape[-1]:
        y[..., :-d] += beta_d * y[..., d:]
        d, beta_d = 2 * d, beta_d * beta_d
    return y


def backward_sum_segments(c: np.ndarray, beta: Any, left: np.ndarray) -> np.ndarray:
    """:func:`backward_sum` of every segment of a flat array: y_t = c_t + beta y_{t+1}.

    The segments (episodes, one after another) need no padding: ``left[t]`` is the number of
    elements of t's segment after t, and a pass with offset d adds beta^d y_{t+d} only where
    ``left[t] >= d``. Where :func:`backward_sum` would add the zeros of a padded row, this
    adds nothing, so the two give the same numbers.

    Parameters
    ----------
    c : ndarray, shape (n,)
        The terms c_t of every segment, in order.
    beta : float or ndarray of shape (n,)
        The factor (of each element), in [0, 1].
    left : ndarray of int, shape (n,)
        How many elements of its segment follow each one.

    Returns
    -------
    ndarray, shape (n,)
        The discounted sums y_t, each within its segment.

    Examples
    --------
    >>> backward_sum_segments(np.ones(5), 0.5, np.array([2, 1, 0, 1, 0])).tolist()
    [1.75, 1.5, 1.0, 1.5, 1.0]
    """
    y = np.array(c, dtype=float)
    d, beta_d = 1, beta
    while y.size and d <= left.max():
        inside = left[:-d] >= d
        factor = beta_d if np.ndim(beta_d) == 0 else beta_d[:-d]
        y[:-d] += np.where(inside, factor * y[d:], 0.0)
        d, beta_d = 2 * d, beta_d * beta_d
    return y


def apply_in_order(
    V: np.ndarray, run: np.ndarray, s: np.ndarray, G: np.ndarray, alpha: float | np.ndarray
) -> None:
    """The updates V(run_i, s_i) <- V(run_i, s_i) + alpha [G_i - V(run_i, s_i)], i = 0, 1, ...

    applied one after the other, as the book's loop does, but in a few vectorised steps: an
    entry updated c times in a row, with targets G_1 .. G_c, ends at
    (1 - alpha)^c V + sum_l alpha (1 - alpha)^(c - l) G_l. ``V`` is changed in place.

    Parameters
    ----------
    V : ndarray, shape (runs, S), C-contiguous
        The values to update.
    run, s : ndarray of int, shape (m,)
        The entry of each update, in the order the updates are made.
    G : ndarray, shape (m,)
        The target of each update.
    alpha : float or ndarray of shape (runs,)
        The step size (of each run: update i uses ``alpha[run_i]``).

    Examples
    --------
    >>> V = np.zeros((1, 2))
    >>> apply_in_order(V, np.array([0, 0]), np.array([1, 1]), np.array([1.0, 1.0]), 0.5)
    >>> V.tolist()
    [[0.0, 0.75]]
    """
    key = run * V.shape[1] + s
    order = np.argsort(key, kind="stable")  # the updates of each entry together, in order
    key = key[order]
    end = np.searchsorted(key, key, side="right")  # one past the last update of the entry
    later = end - 1 - np.arange(key.size)  # updates of the same entry after this one
    last = later == 0
    start = np.concatenate([[0], end[last][:-1]])  # where each entry's updates begin
    flat = V.reshape(-1)
    a = alpha[run[order]] if isinstance(alpha, np.ndarray) else alpha  # of each update
    moved = np.add.reduceat(a * (1.0 - a) ** later * G[order], start)
    a_last = a[last] if isinstance(a, np.ndarray) else a  # ... of each entry's last update
    flat[key[last]] = (1.0 - a_last) ** (end[last] - start) * flat[key[last]] + moved
