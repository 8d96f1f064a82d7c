"""The finite MDP: one data model for every tabular method of the course.

A :class:`FiniteMDP` stores the four-argument dynamics p(s', r | s, a) of the notes (Sutton &
Barto, 2nd ed., section 3.1) as flat outcome arrays, one row per state-action pair in the
CSR style: the outcomes of pair (s, a) are the entries ``k`` in
``range(indptr[s * A + a], indptr[s * A + a + 1])``, each a next state ``next_state[k]``
reached with probability ``prob[k]`` and reward ``reward[k]``.

The same object is a batched simulator: :meth:`FiniteMDP.reset` and :meth:`FiniteMDP.step` take
and return arrays, so a whole batch of independent runs advances in one numpy call.

Conventions
-----------
* ``terminal[s]`` marks an *arrival* state: absorbing, with zero reward. An episode ends on
  entering one, and ``step`` reports ``terminated`` then. The rows of a terminal state are
  always the absorbing self-loop, whatever a constructor was given for them.
* ``allowed[s, a]`` is the action set A(s). A pair outside it has no outcomes (an empty row);
  DP never backs it up and the simulator refuses it.
* Outcomes are kept in a canonical order (by next state, then reward) with equal outcomes
  merged and zero-probability ones dropped, so two MDPs with the same dynamics compare equal.
* A reward that is a continuous random variable is an outcome's mean ``reward[k]`` plus
  Gaussian noise of standard deviation ``reward_std[k]`` that only the simulator samples;
  DP and every expectation see the mean.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable, Mapping, Sequence
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse as sp

from rlbook._arrays import readonly
from rlbook._typing import Step
from rlbook._validation import (
    PROB_TOL,
    RNGLike,
    as_array,
    check_distribution,
    check_gamma,
    check_labels,
    check_rng,
    check_sizes,
    unknown_name,
)

#: Largest number of entries (S * A * S) for which the dense view ``P`` may be built.
DENSE_LIMIT = 50_000_000


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class FiniteMDP:
    """A finite Markov decision process p(s', r | s, a) with a batched simulator.

    Build one with :meth:`from_arrays`, :meth:`from_outcomes`, :meth:`from_transitions` or
    :meth:`from_gymnasium`, or take one from :func:`rlbook.envs.make`; the fields below are
    what every constructor fills in and checks.

    Attributes
    ----------
    n_states, n_actions : int
        The sizes S and A.
    indptr : ndarray of int, shape (S * A + 1,)
        Outcomes of pair (s, a) live in ``indptr[s * A + a] : indptr[s * A + a + 1]``.
    next_state, prob, reward : ndarray, shape (K,)
        One entry per outcome: s', p(s', r | s, a) and r.
    terminal : ndarray of bool, shape (S,)
        Absorbing arrival states.
    initial : ndarray of float, shape (S,)
        Start-state distribution.
    gamma : float
        Discount factor, 0 <= gamma <= 1.
    allowed : ndarray of bool, shape (S, A)
        The action sets A(s).
    reward_std : ndarray of float, shape (K,), or None
        Standard deviation of Gaussian noise on each outcome's reward (simulator only).
    state_labels, action_labels : tuple
        Names of states (hashable, e.g. ``(row, col)``) and actions (strings).
    grid_shape : (int, int) or None
        ``(rows, cols)`` of a grid world's drawing.
    grid_cells : ndarray of int, shape (S, 2), or None
        ``(row, col)`` of each state in the drawing, ``(-1, -1)`` for a state not drawn.
    name : str
        A short name for reprs and titles.
    """

    n_states: int
    n_actions: int
    indptr: np.ndarray
    next_state: np.ndarray
    prob: np.ndarray
    reward: np.ndarray
    terminal: np.ndarray
    initial: np.ndarray
    gamma: float
    allowed: np.ndarray
    reward_std: np.ndarray | None = None
    state_labels: tuple = ()
    action_labels: tuple = ()
    grid_shape: tuple[int, int] | None = None
    grid_cells: np.ndarray | None = None
    name: str = "mdp"

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_outcomes(
        cls,
        n_states: int,
        n_actions: int,
        indptr: Sequence[int] | np.ndarray,
        next_state: Sequence[int] | np.ndarray,
        prob: Sequence[float] | np.ndarray,
        reward: Sequence[float] | np.ndarray,
        *,
        gamma: float,
        initial: Sequence[float] | np.ndarray | None = None,
        terminal: Sequence[bool] | np.ndarray | None = None,
        allowed: np.ndarray | None = None,
        reward_std: Sequence[float] | np.ndarray | None = None,
        state_labels: Sequence[Hashable] | None = None,
        action_labels: Sequence[str] | None = None,
        grid_shape: tuple[int, int] | None = None,
        grid_cells: np.ndarray | None = None,
        name: str = "mdp",
    ) -> FiniteMDP:
        """Build an MDP from the flat outcome arrays themselves (no dense array is made).

        Parameters
        ----------
        n_states, n_actions : int
            S and A.
        indptr : array of int, shape (S * A + 1,)
            Row pointers: the outcomes of pair ``s * A + a`` are ``indptr[i]:indptr[i + 1]``.
        next_state, prob, reward : arrays, shape (K,)
            s', p and r of each outcome.
        gamma : float
            Discount factor in [0, 1].
        initial : array, shape (S,), optional
            Start distribution; uniform over non-terminal states by default.
        terminal : array of bool, shape (S,), optional
            Absorbing states; their rows are replaced by the zero-reward self-loop.
        allowed : array of bool, shape (S, A), optional
            A(s); pairs outside it must have no outcome of positive probability.
            Default: every pair with outcomes.
        reward_std : array, shape (K,), optional
            Gaussian reward noise per outcome, sampled by the simulator only.
        state_labels : sequence of hashable, optional
            Distinct names of the states; the ints ``0 .. S - 1`` by default.
        action_labels : sequence of str, optional
            Distinct names of the actions; ``"0" .. str(A - 1)`` by default.
        grid_shape : (int, int), optional
            ``(rows, cols)`` of a grid world's drawing; none by default.
        grid_cells : array of int, shape (S, 2), optional
            ``(row, col)`` of each state, ``(-1, -1)`` if not drawn; needed with ``grid_shape``.
        name : str
            A short name for reprs and titles.

        Returns
        -------
        FiniteMDP
            Outcomes in canonical order, terminal rows the zero-reward self-loop.

        Examples
        --------
        A two-state chain: from state 0 either action reaches the terminal state 1 with
        reward 1.

        >>> import rlbook as rl
        >>> mdp = rl.FiniteMDP.from_outcomes(2, 2, [0, 1, 2, 3, 4], [1, 1, 1, 1],
        ...                                  [1, 1, 1, 1], [1.0, 1.0, 0.0, 0.0],
        ...                                  gamma=1.0, terminal=[False, True])
        >>> mdp.R[0].tolist()
        [1.0, 1.0]
        """
        S, A = check_sizes(n_states, n_actions)
        indptr = as_array("indptr", indptr, np.int64, (S * A + 1,))
        K = int(indptr[-1]) if indptr.size else 0
        if indptr[0] != 0 or np.any(np.diff(indptr) < 0):
            raise ValueError("indptr must start at 0 and never decrease")
        next_state = as_array("next_state", next_state, np.int64, (K,))
        prob = as_array("prob", prob, np.float64, (K,))
        reward = as_array("reward", reward, np.float64, (K,))
        std = None if reward_std is None else as_array("reward_std", reward_std, np.float64, (K,))
        labels = check_labels("state_labels", state_labels, S, "states")
        actions = check_labels("action_labels", action_labels, A, "actions")
        pair = np.repeat(np.arange(S * A), np.diff(indptr))

        def where(k: int) -> str:
            s, a = divmod(int(pair[k]), A)
            return f"state {labels[s]!r}, action {actions[a]!r}"

        bad = np.flatnonzero((next_state < 0) | (next_state >= S))
        if bad.size:
            k = bad[0]
            raise ValueError(f"{where(k)}: next state {next_state[k]} is out of range 0..{S - 1}")
        for field, values in (("probability", prob), ("reward", reward)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise ValueError(f"{where(bad[0])}: {field} is {values[bad[0]]}, not finite")
        bad = np.flatnonzero(prob < 0)
        if bad.size:
            raise ValueError(f"{where(bad[0])}: probability {prob[bad[0]]:g} is negative")
        if std is not None:
            bad = np.flatnonzero(~np.isfinite(std) | (std < 0))
            if bad.size:
                raise ValueError(f"{where(bad[0])}: reward_std {std[bad[0]]:g} is not >= 0")

        terminal = (
            np.zeros(S, bool) if terminal is None else as_array("terminal", terminal, bool, (S,))
        )
        total = np.bincount(pair, weights=prob, minlength=S * A)
        if allowed is None:
            allowed = (total > 0).reshape(S, A)
        else:
            allowed = as_array("allowed", allowed, bool, (S, A)).copy()
        allowed[terminal] = True
        flat_allowed = allowed.ravel()
        for i in np.flatnonzero(~terminal.repeat(A) & (np.abs(total - flat_allowed) > PROB_TOL)):
            s, a = divmod(int(i), A)
            what = "probabilities sum to" if flat_allowed[i] else "is outside A(s) but sums to"
            raise ValueError(
                f"state {labels[s]!r}, action {actions[a]!r}: {what} {total[i]:.12g}, "
                f"not {int(flat_allowed[i])}"
            )
        empty = np.flatnonzero(~terminal & ~allowed.any(axis=1))
        if empty.size:
            raise ValueError(f"state {labels[empty[0]]!r} is not terminal but has no action")
        if terminal.all():
            raise ValueError("every state is terminal: there is nowhere to start")

        keep = ~terminal[pair // A] & (prob > 0)
        loops = np.flatnonzero(terminal).repeat(A) * A + np.tile(np.arange(A), terminal.sum())
        pair = np.concatenate([pair[keep], loops])
        next_state = np.concatenate([next_state[keep], loops // A])
        prob = np.concatenate([prob[keep], np.ones(loops.size)])
        reward = np.concatenate([reward[keep], np.zeros(loops.size)])
        if std is not None:
            std = np.concatenate([std[keep], np.zeros(loops.size)])
        pair, next_state, prob, reward, std = _canonical(pair, next_state, prob, reward, std)
        indptr = np.searchsorted(pair, np.arange(S * A + 1), side="left")

        if initial is None:
            initial = (~terminal) / np.count_nonzero(~terminal)
        initial = check_distribution("initial", initial, S, labels)
        cells = None
        if grid_shape is not None:
            grid_shape = (int(grid_shape[0]), int(grid_shape[1]))
            cells = as_array("grid_cells", grid_cells, np.int64, (S, 2))
            inside = ((cells >= 0) & (cells < grid_shape)).all(axis=1)
            bad = np.flatnonzero(~inside & ~(cells == -1).all(axis=1))
            if bad.size:
                raise ValueError(
                    f"grid_cells: state {labels[bad[0]]!r} is at {tuple(cells[bad[0]].tolist())}, "
                    f"outside the {grid_shape[0]} x {grid_shape[1]} grid (use (-1, -1) for a "
                    f"state that is not drawn)"
                )
        noise = None if std is None or not std.any() else readonly(np.ascontiguousarray(std))
        return cls(
            n_states=S,
            n_actions=A,
            indptr=readonly(np.ascontiguousarray(indptr.astype(np.int64))),
            next_state=readonly(np.ascontiguousarray(next_state)),
            prob=readonly(np.ascontiguousarray(prob)),
            reward=readonly(np.ascontiguousarray(reward)),
            terminal=readonly(np.ascontiguousarray(terminal)),
            initial=readonly(np.ascontiguousarray(initial)),
            gamma=check_gamma(gamma),
            allowed=readonly(np.ascontiguousarray(allowed)),
            reward_std=noise,
            state_labels=labels,
            action_labels=actions,
            grid_shape=grid_shape,
            grid_cells=None if cells is None else readonly(np.ascontiguousarray(cells)),
            name=str(name),
        )

    @classmethod
    def from_arrays(
        cls,
        P: np.ndarray,
        R: np.ndarray,
        *,
        gamma: float,
        initial: Sequence[float] | np.ndarray | None = None,
        terminal: Sequence[bool] | np.ndarray | None = None,
        allowed: np.ndarray | None = None,
        **labels: Any,
    ) -> FiniteMDP:
        """Build an MDP from dense arrays ``P[s, a, s']`` and ``R[s, a]`` or ``R[s, a, s']``.

        Parameters
        ----------
        P : array, shape (S, A, S)
            Transition probabilities p(s' | s, a).
        R : array, shape (S, A) or (S, A, S)
            The expected reward r(s, a), or the reward r(s, a, s') of each transition; finite.
        gamma : float
            Discount factor in [0, 1].
        initial : array, shape (S,), optional
            Start distribution; uniform over non-terminal states by default.
        terminal : array of bool, shape (S,), optional
            Absorbing states; their rows are replaced by the zero-reward self-loop.
        allowed : array of bool, shape (S, A), optional
            A(s); by default every pair whose row of ``P`` has positive probability.
        **labels
            ``state_labels``, ``action_labels``, ``grid_shape``, ``grid_cells`` or ``name``,
            as in :meth:`from_outcomes`.

        Returns
        -------
        FiniteMDP
            One outcome per positive entry of ``P``.

        Examples
        --------
        >>> import numpy as np, rlbook as rl
        >>> P = np.array([[[0.5, 0.5]], [[0.0, 1.0]]])      # S = 2, A = 1
        >>> mdp = rl.FiniteMDP.from_arrays(P, np.array([[1.0], [0.0]]), gamma=0.9,
        ...                                terminal=[False, True])
        >>> mdp.n_states, mdp.n_actions
        (2, 1)
        """
        P = np.asarray(P, dtype=np.float64)
        if P.ndim != 3 or P.shape[0] != P.shape[2]:
            raise ValueError(f"P must have shape (S, A, S), got {P.shape}")
        S, A, _ = P.shape
        R = np.asarray(R, dtype=np.float64)
        if R.shape == (S, A):
            R = np.broadcast_to(R[:, :, None], (S, A, S))
        elif R.shape != (S, A, S):
            raise ValueError(f"R must have shape (S, A) = {(S, A)} or (S, A, S), got {R.shape}")
        # Checked here, not only on the outcomes: a NaN where P is 0 would otherwise be dropped.
        bad = np.argwhere(~np.isfinite(R))
        if bad.size:
            s, a = int(bad[0][0]), int(bad[0][1])
            states = check_labels("state_labels", labels.get("state_labels"), S, "states")
            actions = check_labels("action_labels", labels.get("action_labels"), A, "actions")
            raise ValueError(
                f"state {states[s]!r}, action {actions[a]!r}: reward is "
                f"{R[tuple(bad[0])]}, not finite"
            )
        flat = P.reshape(S * A, S)
        rows, cols = np.nonzero(flat)
        indptr = np.searchsorted(rows, np.arange(S * A + 1))
        return cls.from_outcomes(
            S,
            A,
            indptr,
            cols,
            flat[rows, cols],
            R.reshape(S * A, S)[rows, cols],
            gamma=gamma,
            initial=initial,
            terminal=terminal,
            allowed=allowed,
            **labels,
        )

    @classmethod
    def from_transitions(
        cls,
        table: Mapping[int, Mapping[int, Sequence[tuple]]],
        *,
        gamma: float,
        n_actions: int | None = None,
        initial: Sequence[float] | np.ndarray | None = None,
        **labels: Any,
    ) -> FiniteMDP:
        """Build an MDP from a gymnasium toy-text table ``{s: {a: [(p, s', r, done), ...]}}``.

        A state is terminal when some transition enters it with ``done`` true; a table that
        also enters it with ``done`` false from a non-terminal state is rejected as
        inconsistent. An action with an empty outcome list is outside A(s).

        Parameters
        ----------
        table : mapping
            ``{s: {a: [(p, s', r, done), ...]}}`` with states ``0 .. S - 1``.
        gamma : float
            Discount factor in [0, 1].
        n_actions : int, optional
            A; by default one more than the largest action in ``table``.
        initial : array, shape (S,), optional
            Start distribution; uniform over non-terminal states by default.
        **labels
            ``state_labels``, ``action_labels``, ``grid_shape``, ``grid_cells`` or ``name``,
            as in :meth:`from_outcomes`.

        Returns
        -------
        FiniteMDP
            States and actions numbered as in ``table``.
        """
        from rlbook.interop.gymnasium import transitions_to_outcomes

        arrays, terminal, allowed = transitions_to_outcomes(table, n_actions, initial)
        return cls.from_outcomes(
            *arrays, gamma=gamma, initial=initial, terminal=terminal, allowed=allowed, **labels
        )

    @classmethod
    def from_gymnasium(cls, env: Any, *, gamma: float, **labels: Any) -> FiniteMDP:
        """Read the ``P`` table of a gymnasium environment (through any wrappers).

        Works for every toy-text style environment: FrozenLake-v1, CliffWalking-v1, Taxi-v4
        and the environments of :meth:`to_gymnasium`. The environment's
        ``initial_state_distrib`` becomes ``initial``.

        Parameters
        ----------
        env : gymnasium.Env
            An environment whose unwrapped form has a toy-text table ``P``.
        gamma : float
            Discount factor in [0, 1] (gymnasium environments do not carry one).
        **labels
            ``state_labels``, ``action_labels``, ``grid_shape``, ``grid_cells`` or ``name``,
            overriding what is read from ``env``.

        Returns
        -------
        FiniteMDP
            Named after the environment's class, with a grid layout and action labels when
            the environment has them.

        Examples
        --------
        >>> import gymnasium as gym, rlbook as rl
        >>> mdp = rl.FiniteMDP.from_gymnasium(gym.make("FrozenLake-v1"), gamma=0.99)
        >>> mdp.n_states, mdp.n_actions, int(mdp.terminal.sum())
        (16, 4, 5)
        """
        from rlbook.interop.gymnasium import from_gymnasium

        return from_gymnasium(cls, env, gamma=gamma, **labels)

    def to_gymnasium(self, render_mode: str | None = None) -> Any:
        """A ``gymnasium.Env`` with Discrete spaces simulating this MDP.

        It exposes the toy-text table ``P`` and ``initial_state_distrib``, so that
        ``FiniteMDP.from_gymnasium(mdp.to_gymnasium(), gamma=mdp.gamma) == mdp``.

        Parameters
        ----------
        render_mode : {None, "ansi"}
            Gymnasium's render mode; ``"ansi"`` renders the current state's label as text.

        Returns
        -------
        gymnasium.Env
            The simulator; ``info["action_mask"]`` gives A(s).
        """
        from rlbook.interop.gymnasium import FiniteMDPEnv

        return FiniteMDPEnv(self, render_mode=render_mode)

    def with_gamma(self, gamma: float) -> FiniteMDP:
        """The same dynamics with another discount factor.

        Parameters
        ----------
        gamma : float
            The new discount factor, in [0, 1].

        Returns
        -------
        FiniteMDP
            A copy with ``gamma`` replaced.
        """
        return dataclasses.replace(self, gamma=check_gamma(gamma))

    def with_initial(self, initial: Hashable | Sequence[float] | np.ndarray) -> FiniteMDP:
        """The same MDP with another start distribution: a state label, or a distribution.

        Parameters
        ----------
        initial : state label or array of shape (S,)
            A state label (every episode starts there), or a start distribution.

        Returns
        -------
        FiniteMDP
            A copy with ``initial`` replaced.
        """
        try:
            is_label = initial in self._label_index
        except TypeError:  # an unhashable list or array: a distribution
            is_label = False
        if is_label:
            one_hot = np.zeros(self.n_states)
            one_hot[self._label_index[initial]] = 1.0  # a label: ``in`` found it hashable
            initial = one_hot
        elif isinstance(initial, Hashable) and not _one_per_state(initial, self.n_states):
            raise self._unknown_state(initial)  # not a distribution: an unknown label, say so
        dist = check_distribution("initial", initial, self.n_states, self.state_labels)
        return dataclasses.replace(self, initial=readonly(np.ascontiguousarray(dist)))

    # ------------------------------------------------------------------ derived views
    @cached_property
    def pair(self) -> np.ndarray:
        """The pair index ``s * A + a`` of every outcome, shape (K,)."""
        pair = np.repeat(np.arange(self.n_states * self.n_actions), np.diff(self.indptr))
        return readonly(np.ascontiguousarray(pair))

    @cached_property
    def R(self) -> np.ndarray:
        """Expected reward r(s, a) = sum over outcomes of p * r, shape (S, A)."""
        S, A = self.n_states, self.n_actions
        r = np.bincount(self.pair, weights=self.prob * self.reward, minlength=S * A)
        return readonly(np.ascontiguousarray(r.reshape(S, A)))

    @cached_property
    def P_sparse(self) -> sp.csr_array:
        """Transition probabilities p(s' | s, a) as a sparse (S * A) x S matrix."""
        S, A = self.n_states, self.n_actions
        P = sp.csr_array((self.prob, (self.pair, self.next_state)), shape=(S * A, S))
        P.sum_duplicates()
        for array in (P.data, P.indices, P.indptr):  # a cached view: nobody may edit it
            array.setflags(write=False)
        return P

    @cached_property
    def P(self) -> np.ndarray:
        """Transition probabilities p(s' | s, a) as a dense (S, A, S) array (small MDPs only)."""
        S, A = self.n_states, self.n_actions
        if S * A * S > DENSE_LIMIT:
            raise ValueError(
                f"the dense view P would have {S * A * S:,} entries (S={S}, A={A}); "
                f"use P_sparse for MDPs this large"
            )
        P = np.zeros((S * A, S))
        np.add.at(P, (self.pair, self.next_state), self.prob)
        return readonly(np.ascontiguousarray(P.reshape(S, A, S)))

    @cached_property
    def _cumulative(self) -> np.ndarray:
        """Pair index plus the within-row cumulative probability: one searchsorted samples."""
        c = np.cumsum(self.prob)
        start = np.concatenate([[0.0], c])[self.indptr[:-1]]
        within = c - start[self.pair]
        last = self.indptr[1:][np.diff(self.indptr) > 0] - 1
        within[last] = 1.0
        return self.pair + within

    @cached_property
    def deterministic(self) -> bool:
        """True when every allowed pair has exactly one outcome."""
        counts = np.diff(self.indptr)
        return bool(np.all(counts[self.allowed.ravel()] == 1))

    @cached_property
    def _label_index(self) -> dict:
        return {label: s for s, label in enumerate(self.state_labels)}

    def state_index(self, label: Hashable) -> int:
        """The index of the state called ``label``.

        Parameters
        ----------
        label : hashable
            One of ``state_labels``; anything else is a ValueError.

        Returns
        -------
        int
            Its position in ``state_labels``.
        """
        try:
            return self._label_index[label]
        except (KeyError, TypeError):
            raise self._unknown_state(label) from None

    def _unknown_state(self, label: Any) -> ValueError:
        if (
            isinstance(label, (int, np.integer))
            and not isinstance(label, bool)
            and self.state_labels == tuple(range(self.n_states))
        ):
            return ValueError(f"state {label} is out of range 0..{self.n_states - 1}")
        return unknown_name("state", label, map(str, self.state_labels[:50]))

    def to_grid(self, values: np.ndarray) -> np.ndarray:
        """Lay per-state ``values`` (..., S) on the grid: shape (..., rows, cols), NaN elsewhere.

        Parameters
        ----------
        values : array, shape (..., S)
            One value per state on the last axis.

        Returns
        -------
        ndarray, shape (..., rows, cols)
            The values at their states' cells, NaN at cells with no state.
        """
        cells = self.grid_cells
        if self.grid_shape is None or cells is None:
            raise ValueError(f"{self.name} is not a grid world: it has no grid layout")
        values = np.asarray(values, dtype=float)
        if values.shape[-1:] != (self.n_states,):
            raise ValueError(
                f"values must have a last axis of {self.n_states} states, got shape {values.shape}"
            )
        grid = np.full(values.shape[:-1] + self.grid_shape, np.nan)
        drawn = cells[:, 0] >= 0
        rows, cols = cells[drawn].T
        grid[..., rows, cols] = values[..., drawn]
        return grid

    # ------------------------------------------------------------------ simulator
    def reset(self, rng: RNGLike = None, size: int | None = None) -> np.ndarray:
        """Draw start states from ``initial``: an int, or an array of ``size`` of them.

        Parameters
        ----------
        rng : None, int, numpy.random.SeedSequence or numpy.random.Generator
            Randomness of the draws; a seed or None makes a new Generator.
        size : int, optional
            How many start states to draw; a single one by default.

        Returns
        -------
        ndarray of int
            State indices of shape ``(size,)``, or one numpy int when ``size`` is None.
        """
        rng = check_rng(rng)
        u = rng.random(size)
        c, last = self._initial_cumulative
        s = np.searchsorted(c, u * c[-1], side="right")
        # u * c[-1] can round up to c[-1]; never return a state of probability 0 then.
        return np.minimum(s, last)

    @cached_property
    def _initial_cumulative(self) -> tuple[np.ndarray, int]:
        """The cumulative start distribution, and the last state of positive start probability.

        Each episode's restart draws from these.
        """
        return np.cumsum(self.initial), int(np.flatnonzero(self.initial > 0)[-1])

    def step(self, s: np.ndarray | int, a: np.ndarray | int, rng: RNGLike = None) -> Step:
        """Sample one step for arrays of states and actions (one numpy call for a batch).

        A terminal state steps to itself with zero reward.

        Parameters
        ----------
        s : int or array of int
            State indices.
        a : int or array of int
            Action indices, broadcast against ``s``; each must be in A(s).
        rng : None, int, numpy.random.SeedSequence or numpy.random.Generator
            Randomness of the outcomes (and reward noise); a seed or None makes a new Generator.

        Returns
        -------
        Step
            ``(next_state, reward, terminated)``, each of the broadcast shape of ``s`` and
            ``a``; ``terminated`` is ``terminal[next_state]``.
        """
        s = np.asarray(s)
        a = np.asarray(a)
        if not (np.issubdtype(s.dtype, np.integer) and np.issubdtype(a.dtype, np.integer)):
            raise TypeError(f"states and actions must be integers, got {s.dtype} and {a.dtype}")
        s, a = np.broadcast_arrays(s, a)
        for what, x, n in (("state", s, self.n_states), ("action", a, self.n_actions)):
            out = (x < 0) | (x >= n)
            if np.any(out):
                raise ValueError(f"{what} {x[out].flat[0]} is out of range 0..{n - 1}")
        ok = self.allowed[s, a]
        if not np.all(ok):
            bad = np.flatnonzero(~ok.ravel())[0]
            raise ValueError(
                f"action {self.action_labels[a.ravel()[bad]]!r} is not allowed in state "
                f"{self.state_labels[s.ravel()[bad]]!r}"
            )
        return self._outcomes(s * self.n_actions + a, check_rng(rng))

    def _outcomes(self, idx: np.ndarray, rng: np.random.Generator) -> Step:
        """Sample the outcomes of the pairs ``idx = s * A + a``, checked by the caller.

        The simulator of :meth:`step` without its checks, for loops that choose only allowed
        actions (:class:`rlbook.engine.episodes.Episodes` checks each batch more cheaply).
        """
        if self.deterministic:
            k = self.indptr[idx]
        else:
            k = np.searchsorted(self._cumulative, idx + rng.random(idx.shape), side="right")
            # idx + u rounds up to idx + 1 when u is within an ulp of 1 (more likely the
            # larger idx is): keep the sample inside the row of its own pair.
            k = np.clip(k, self.indptr[idx], self.indptr[idx + 1] - 1)
        s_next = self.next_state[k]
        r = self.reward[k]
        if self.reward_std is not None:
            r = r + self.reward_std[k] * rng.standard_normal(idx.shape)
        return Step(s_next, r, self.terminal[s_next])

    # ------------------------------------------------------------------ comparison, repr
    def __eq__(self, other: object) -> bool:
        """Same sizes, discount and dynamics (the canonical outcome arrays); labels aside."""
        if not isinstance(other, FiniteMDP):
            return NotImplemented
        sizes = (self.n_states, self.n_actions, self.gamma)
        same = sizes == (other.n_states, other.n_actions, other.gamma)
        arrays = ("indptr", "next_state", "prob", "reward", "terminal", "initial", "allowed")
        return (
            same
            and all(np.array_equal(getattr(self, f), getattr(other, f)) for f in arrays)
            and _same_std(self.reward_std, other.reward_std)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        """``FiniteMDP(name: sizes, outcomes, gamma)``."""
        return (
            f"FiniteMDP({self.name!r}: {self.n_states} states ({int(self.terminal.sum())} "
            f"terminal), {self.n_actions} actions, {self.prob.size} outcomes, "
            f"gamma={self.gamma:g})"
        )


# ---------------------------------------------------------------------- helpers
def _same_std(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return np.array_equal(a, b)


def _one_per_state(x: Any, n: int) -> bool:
    """Whether ``x`` (any object: a label or a distribution) has ``n`` entries on its first axis.

    A tuple of S numbers is hashable but is a distribution; a scalar or a tuple of another
    length is a label.
    """
    return np.ndim(x) != 0 and len(x) == n


def _is_sorted(*keys: np.ndarray) -> bool:
    """Whether consecutive outcomes are in lexicographic order of ``keys``.

    The keys come most significant first; when they are in order, the canonical sort can be
    skipped.
    """
    tied = np.ones(max(keys[0].size - 1, 0), bool)  # equal on every key looked at so far
    for key in keys:
        step = np.diff(key)
        if np.any(tied & (step < 0)):
            return False
        tied &= step == 0
    return True


def _canonical(
    pair: np.ndarray,
    next_state: np.ndarray,
    prob: np.ndarray,
    reward: np.ndarray,
    std: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Sort outcomes by (pair, s', r, std) and merge the equal ones."""
    if not _is_sorted(pair, next_state, reward, *(() if std is None else (std,))):
        keys = [reward, next_state, pair] if std is None else [std, reward, next_state, pair]
        order = np.lexsort(keys)
        pair, next_state = pair[order], next_state[order]
        prob, reward = prob[order], reward[order]
        std = None if std is None else std[order]
    new = np.ones(pair.size, bool)
    new[1:] = (pair[1:] != pair[:-1]) | (next_state[1:] != next_state[:-1])
    new[1:] |= reward[1:] != reward[:-1]
    if std is not None:
        new[1:] |= std[1:] != std[:-1]
    if new.all():
        return pair, next_state, prob, reward, std
    group = np.cumsum(new) - 1
    prob = np.bincount(group, weights=prob)
    first = np.flatnonzero(new)
    std = None if std is None else std[first]
    return pair[first], next_state[first], prob, reward[first], std
