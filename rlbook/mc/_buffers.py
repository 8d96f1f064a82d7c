"""Per-run episode buffers and per-episode records for the Monte Carlo methods (:mod:`rlbook.mc`).

A Monte Carlo method learns only from complete episodes S_0, A_0, R_1, ..., S_{T-1},
A_{T-1}, R_T. With runs in lockstep, each run writes its step t at column t of its own row of
padded arrays of shape (runs, capacity); the capacity doubles when an episode outgrows it.
When some runs' episodes end, :meth:`EpisodeBuffer.take` copies those rows out as (n, L)
blocks, L the longest of the n episodes, with the rewards past each episode's end zeroed
(and ratio-like fields set to 1), so one backward loop over columns t = L-1, ..., 0 computes
the returns G_t <- gamma G_{t+1} + R_{t+1} of all n episodes at once: for a shorter episode,
G stays 0 until its own last step.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rlbook.engine.episodes import Transition


@dataclasses.dataclass(frozen=True)
class Finished:
    """The complete episodes that ended on one tick, as padded (n, L) blocks.

    ``run`` (n,) are their runs, ``length`` (n,) their numbers of steps T; column t holds
    S_t, A_t and R_{t+1}; ``valid[i, t]`` is t < T of episode i. Fields named in
    ``extra`` (per-step floats such as b(A_t | S_t)) are 1 past an episode's end.
    """

    run: np.ndarray
    length: np.ndarray
    valid: np.ndarray
    S: np.ndarray
    A: np.ndarray
    R: np.ndarray
    extra: dict

    @property
    def n(self) -> int:
        """How many episodes."""
        return self.run.size

    @property
    def L(self) -> int:
        """The padded length: the longest of the episodes (0 when there are none)."""
        return self.S.shape[1]


class EpisodeBuffer:
    """The steps of every run's current episode, one row per run.

    Parameters
    ----------
    runs : int
        Rows of the buffer.
    extra : tuple of str
        Names of additional per-step float fields (written by :meth:`write`).
    capacity : int
        Initial number of columns; doubled whenever a step index reaches it.
    """

    def __init__(self, runs: int, *, extra: tuple[str, ...] = (), capacity: int = 16):
        self.rows = np.arange(runs)
        self.S = np.zeros((runs, capacity), dtype=np.int64)
        self.A = np.zeros((runs, capacity), dtype=np.int64)
        self.R = np.zeros((runs, capacity))
        self.extra = {name: np.ones((runs, capacity)) for name in extra}

    def _grow(self, needed: int) -> None:
        capacity = self.S.shape[1]
        while capacity < needed:
            capacity *= 2
        pad = capacity - self.S.shape[1]
        self.S = np.pad(self.S, ((0, 0), (0, pad)))
        self.A = np.pad(self.A, ((0, 0), (0, pad)))
        self.R = np.pad(self.R, ((0, 0), (0, pad)))
        self.extra = {
            k: np.pad(v, ((0, 0), (0, pad)), constant_values=1.0) for k, v in self.extra.items()
        }

    def write(self, step: Transition, **extra: np.ndarray) -> None:
        """Store S_t, A_t, R_{t+1} (and the ``extra`` fields) of every run at its column t.

        Parameters
        ----------
        step : Transition
            The lockstep step just taken.
        **extra
            One (runs,) array per name given at construction.
        """
        top = int(step.t.max()) + 1
        if top > self.S.shape[1]:
            self._grow(top)
        self.S[self.rows, step.t] = step.s
        self.A[self.rows, step.t] = step.a
        self.R[self.rows, step.t] = step.r
        for name, value in extra.items():
            self.extra[name][self.rows, step.t] = value

    def take(self, step: Transition) -> Finished:
        """The episodes that ended at a terminal state on this step (truncated ones are left out).

        Parameters
        ----------
        step : Transition
            The step just written.

        Returns
        -------
        Finished
            Their steps as padded blocks; the buffer rows are reused by the next episodes.
        """
        run = (step.done & step.terminated).nonzero()[0]
        length = step.t[run] + 1
        L = int(length.max()) if run.size else 0
        valid = np.arange(L)[None, :] < length[:, None]
        R = np.where(valid, self.R[run, :L], 0.0)
        extra = {k: np.where(valid, v[run, :L], 1.0) for k, v in self.extra.items()}
        return Finished(run, length, valid, self.S[run, :L], self.A[run, :L], R, extra)


def first_visits(keys: np.ndarray, valid: np.ndarray, n_keys: int) -> np.ndarray:
    """Mark the first occurrence of each key within each row (the first visits of a state).

    Parameters
    ----------
    keys : ndarray of int, shape (n, L)
        A state (or state-action pair) index per step, in ``0 .. n_keys - 1``.
    valid : ndarray of bool, shape (n, L)
        The steps that belong to the episodes.
    n_keys : int
        The number of distinct keys.

    Returns
    -------
    ndarray of bool, shape (n, L)
        True at step t when keys[i, t] does not occur at an earlier step of row i.
    """
    n, L = keys.shape
    flat = np.where(valid, keys + n_keys * np.arange(n)[:, None], -1).ravel()
    _, first = np.unique(flat, return_index=True)  # the index of each key's first occurrence
    mark = np.zeros(n * L, dtype=bool)
    mark[first] = True
    return mark.reshape(n, L) & valid


class History:
    """Estimates after every episode of every run: ``array[run, k]`` after k episodes.

    Parameters
    ----------
    values : ndarray, shape (runs, S)
        The initial estimates (row 0 of the history).
    episodes : int
        Episodes per run.
    states : ndarray of int or None
        The states recorded; None for none at all (an empty history).
    """

    def __init__(self, values: np.ndarray, episodes: int, states: np.ndarray | None):
        runs = values.shape[0]
        self.states = states
        if states is None:
            self.array = np.zeros((runs, 0, values.shape[1]))
        else:
            self.array = np.full((runs, episodes + 1, states.size), np.nan)
            self.array[:, 0] = values[:, states]

    def write(self, values: np.ndarray, step: Transition) -> None:
        """Record ``values`` of the runs whose episode ended on ``step``.

        Parameters
        ----------
        values : ndarray, shape (runs, S)
            The estimates after this step's updates.
        step : Transition
            The step; its ``done`` and ``episode`` say which rows to write.
        """
        if self.states is None:
            return
        run = step.done.nonzero()[0]
        self.array[run, step.episode[run] + 1] = values[run[:, None], self.states[None, :]]
