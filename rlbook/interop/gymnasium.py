"""Gymnasium interop: toy-text ``P`` tables in and out of :class:`rlbook.FiniteMDP`."""

from __future__ import annotations

import abc
import copy
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from rlbook._arrays import reachable
from rlbook._typing import Step
from rlbook._validation import check_rng

if TYPE_CHECKING:
    from rlbook.mdp import FiniteMDP

# Action names of gymnasium's toy-text environments, for printing and drawing arrows.
GYM_ACTION_LABELS = {
    "FrozenLakeEnv": ("left", "down", "right", "up"),
    "CliffWalkingEnv": ("up", "right", "down", "left"),
    "TaxiEnv": ("south", "north", "east", "west", "pickup", "dropoff"),
}


def transitions_to_outcomes(
    table: Mapping[int, Mapping[int, Sequence[tuple]]],
    n_actions: int | None,
    initial: Any = None,
) -> tuple[tuple, np.ndarray, np.ndarray]:
    """Flatten ``{s: {a: [(p, s', r, done)]}}`` into the arrays of ``from_outcomes``.

    Terminal states are those entered with ``done`` true. The table is inconsistent when a
    state that can be reached from a start state (through non-terminal states) enters a
    terminal state with ``done`` false; states that no episode reaches (Taxi has some) are not
    held to that.

    Parameters
    ----------
    table : mapping
        The toy-text table, with states ``0 .. S - 1``.
    n_actions : int or None
        A; by default one more than the largest action in ``table``.
    initial : array of shape (S,), optional
        The start distribution, whose support decides which states must be consistent; all
        states when None.

    Returns
    -------
    arrays : tuple
        ``(S, A, indptr, next_state, prob, reward)``, the positional arguments of
        :meth:`rlbook.FiniteMDP.from_outcomes`.
    terminal : ndarray of bool, shape (S,)
        The states entered with ``done`` true.
    allowed : ndarray of bool, shape (S, A)
        The pairs with at least one outcome.
    """
    if not isinstance(table, Mapping):
        raise TypeError(f"expected a mapping {{s: {{a: [(p, s', r, done)]}}}}, got {type(table)}")
    S = len(table)
    if sorted(table) != list(range(S)):
        raise ValueError(f"the table's states must be 0..{S - 1}")
    if initial is not None and np.shape(initial) != (S,):  # before it is used to index
        raise ValueError(f"initial must have shape ({S},), got {np.shape(initial)}")
    A = n_actions or 1 + max((max(row) for row in table.values() if row), default=0)
    rows = []
    for s in range(S):
        actions = table[s]
        if any(not 0 <= a < A for a in actions):
            raise ValueError(f"state {s}: actions must be in 0..{A - 1}, got {sorted(actions)}")
        for a in range(A):
            for outcome in actions.get(a, ()):
                if len(outcome) != 4:
                    raise ValueError(
                        f"state {s}, action {a}: an outcome must be (p, s', r, done), "
                        f"got {outcome!r}"
                    )
                rows.append((s * A + a, *outcome))
    data = np.array(rows, dtype=float).reshape(-1, 5)
    pair = data[:, 0].astype(np.int64)
    p, s_next, r, done = data[:, 1], data[:, 2], data[:, 3], data[:, 4] != 0
    if np.any(s_next != np.round(s_next)) or np.any((s_next < 0) | (s_next >= S)):
        raise ValueError(f"next states must be integers in 0..{S - 1}")
    s_next = s_next.astype(np.int64)
    live = p > 0
    terminal = np.zeros(S, bool)
    terminal[s_next[done & live]] = True
    source_live = (
        live
        & ~terminal[pair // A]
        & _reachable(pair // A, s_next, live, terminal, initial)[pair // A]
    )
    clash = np.flatnonzero(source_live & terminal[s_next] & ~done)
    if clash.size:
        k = clash[0]
        s, a = divmod(int(pair[k]), A)
        raise ValueError(
            f"inconsistent table: state {s_next[k]} is entered with done=True elsewhere but "
            f"with done=False from state {s}, action {a}"
        )
    counts = np.bincount(pair, minlength=S * A)
    indptr = np.concatenate([[0], np.cumsum(counts)])
    allowed = (counts > 0).reshape(S, A)
    return (S, A, indptr, s_next, p, r), terminal, allowed


def _reachable(
    source: np.ndarray, target: np.ndarray, live: np.ndarray, terminal: np.ndarray, initial: Any
) -> np.ndarray:
    """States reachable from the support of ``initial`` (all states when it is None)."""
    if initial is None:
        return np.ones(terminal.size, bool)
    edges = live & ~terminal[source]
    starts = np.flatnonzero(np.asarray(initial, dtype=float) > 0)
    return reachable(terminal.size, source[edges], target[edges], starts)


def _grid_layout(env: Any, S: int) -> dict:
    shape = None
    if getattr(env, "desc", None) is not None:
        shape = np.asarray(env.desc).shape
    elif isinstance(getattr(env, "shape", None), tuple) and len(env.shape) == 2:
        shape = env.shape
    if shape is None or shape[0] * shape[1] != S:
        return {}
    cells = np.stack(np.divmod(np.arange(S), shape[1]), axis=1)
    labels = [tuple(int(x) for x in cell) for cell in cells]
    return {"grid_shape": tuple(shape), "grid_cells": cells, "state_labels": labels}


def from_gymnasium(cls: type[FiniteMDP], env: Any, *, gamma: float, **labels: Any) -> FiniteMDP:
    """Read the ``P`` table of a gymnasium environment: :meth:`rlbook.FiniteMDP.from_gymnasium`.

    ``cls`` is the class to build (:class:`rlbook.FiniteMDP`, passed in by its classmethod).

    Parameters
    ----------
    env : gymnasium.Env
        An environment whose unwrapped form has a toy-text table ``P``.
    gamma : float
        Discount factor in [0, 1].
    **labels
        ``state_labels``, ``action_labels``, ``grid_shape``, ``grid_cells`` or ``name``,
        overriding what is read from ``env``.

    Returns
    -------
    FiniteMDP
        Named after the environment's class, with its grid layout and action labels when
        it has them.
    """
    unwrapped = getattr(env, "unwrapped", env)
    table = getattr(unwrapped, "P", None)
    if not isinstance(table, Mapping):
        raise TypeError(
            f"{type(unwrapped).__name__} has no toy-text transition table P "
            f"({{s: {{a: [(p, s', r, done)]}}}}); only such environments can become a FiniteMDP"
        )
    n_actions = getattr(getattr(unwrapped, "action_space", None), "n", None)
    initial = getattr(unwrapped, "initial_state_distrib", None)
    arrays, terminal, allowed = transitions_to_outcomes(
        table, n_actions and int(n_actions), initial
    )
    S = arrays[0]
    found: dict[str, Any] = {"name": type(unwrapped).__name__}
    if isinstance(unwrapped, FiniteMDPEnv):  # keep the name through a round trip
        found["name"] = unwrapped.mdp.name
    found.update(_grid_layout(unwrapped, S))
    if type(unwrapped).__name__ in GYM_ACTION_LABELS:
        found["action_labels"] = GYM_ACTION_LABELS[type(unwrapped).__name__]
    for key in ("state_labels", "action_labels", "grid_shape", "grid_cells", "reward_std"):
        if getattr(unwrapped, key, None) is not None:
            found[key] = getattr(unwrapped, key)
    found.update(labels)
    return cls.from_outcomes(
        *arrays, gamma=gamma, initial=initial, terminal=terminal, allowed=allowed, **found
    )


class FiniteMDPEnv(gym.Env):
    """A gymnasium environment simulating a :class:`rlbook.FiniteMDP`.

    Observations and actions are Discrete. ``P`` is the toy-text table of the MDP (an action
    outside A(s) has an empty outcome list) and ``initial_state_distrib`` its start
    distribution. ``info["action_mask"]`` gives A(s); an action outside it is a no-op with zero
    reward, so that generic agents and ``gymnasium.utils.env_checker`` can step any action.
    """

    # gymnasium.Env declares metadata as a dict attribute (not a ClassVar): override it as one.
    metadata = {"render_modes": ["ansi"], "render_fps": 4}  # noqa: RUF012

    def __init__(self, mdp: FiniteMDP, render_mode: str | None = None):
        if render_mode not in (None, "ansi"):
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        self.mdp = mdp
        self.render_mode = render_mode
        self.observation_space = gym.spaces.Discrete(mdp.n_states)
        self.action_space = gym.spaces.Discrete(mdp.n_actions)
        self.initial_state_distrib = np.array(mdp.initial)
        self.state_labels = mdp.state_labels
        self.action_labels = mdp.action_labels
        self.grid_shape = mdp.grid_shape
        self.grid_cells = mdp.grid_cells
        self.reward_std = mdp.reward_std
        self.s = 0

    @property
    def P(self) -> dict:
        """The toy-text table ``{s: {a: [(p, s', r, done)]}}``, built on first use."""
        if "_P" not in self.__dict__:
            mdp, A = self.mdp, self.mdp.n_actions
            table: dict = {s: {a: [] for a in range(A)} for s in range(mdp.n_states)}
            done = mdp.terminal[mdp.next_state].tolist()
            outcomes = zip(
                mdp.pair.tolist(),
                mdp.prob.tolist(),
                mdp.next_state.tolist(),
                mdp.reward.tolist(),
                done,
                strict=True,
            )
            for i, p, s2, r, d in outcomes:
                table[i // A][i % A].append((p, s2, r, d))
            self._P = table
        return self._P

    def _info(self) -> dict[str, Any]:
        return {"action_mask": self.mdp.allowed[self.s].astype(np.int8), "prob": 1.0}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        """Start an episode in a state drawn from the MDP's ``initial``.

        Parameters
        ----------
        seed : int, optional
            Reseeds the environment's generator (gymnasium's rule).
        options : dict, optional
            Unused.

        Returns
        -------
        observation : int
            The start state.
        info : dict
            ``action_mask`` (A(s) as int8) and ``prob``.
        """
        super().reset(seed=seed)
        self.s = int(self.mdp.reset(self.np_random))
        return self.s, self._info()

    def step(self, action: Any) -> tuple[int, float, bool, bool, dict[str, Any]]:
        """Sample one step of the MDP; an action outside A(s) is a no-op with zero reward.

        Parameters
        ----------
        action : int
            An action index ``0 .. A - 1``.

        Returns
        -------
        observation : int
            The next state.
        reward : float
            The reward of the step.
        terminated : bool
            Whether the next state is terminal.
        truncated : bool
            Always False: the MDP sets no time limit.
        info : dict
            ``action_mask`` (A(s') as int8) and ``prob``.
        """
        a = int(action)
        if not self.mdp.allowed[self.s, a]:
            return self.s, 0.0, False, False, self._info()
        s_next, r, terminated = self.mdp.step(self.s, a, self.np_random)
        self.s = int(s_next)
        return self.s, float(r), bool(terminated), False, self._info()

    def render(self) -> str | None:
        """The current state's label as text for ``render_mode="ansi"``.

        Returns
        -------
        str or None
            One line, ``state <label>`` (the label's repr), or None without a render mode.
        """
        if self.render_mode == "ansi":
            return f"state {self.mdp.state_labels[self.s]!r}\n"
        return None


# ---------------------------------------------------------------------- batches of copies
class _GymCopies(abc.ABC):
    """Independent copies of a gymnasium environment, stepped as one batched simulator.

    Each run steps its own deep copy of ``env``; the copies are seeded from the ``rng`` of the
    first ``reset``, so a seeded learning run is reproducible. Stepping is a Python loop over
    the copies (gymnasium environments are scalar): the one per-run loop of the package, which
    is why rlbook's own environments, and ``FiniteMDP.from_gymnasium(env)``, are much faster.
    A copy that its own time limit cuts short is reported in ``truncated``.
    """

    def __init__(self, env: gym.Env):
        if not isinstance(env.action_space, gym.spaces.Discrete):
            raise TypeError(
                f"rlbook learns with Discrete actions; this environment's action space is "
                f"{env.action_space}"
            )
        self.template = env
        self.n_actions = int(env.action_space.n)
        self.copies: list[gym.Env] = []
        self.truncated = np.zeros(0, dtype=bool)
        self.name = getattr(getattr(env, "spec", None), "id", None) or type(env).__name__

    @abc.abstractmethod
    def _states(self, observations: Sequence[Any]) -> np.ndarray:
        """The copies' observations as one array of states (each flavour says how)."""

    def reset(self, rng: Any = None, size: int | None = None) -> np.ndarray:
        """Make ``size`` fresh copies, seeded from ``rng``, and return their first states.

        Parameters
        ----------
        rng : None, int or numpy.random.Generator
            Seeds the copies.
        size : int, optional
            How many copies (one if None).

        Returns
        -------
        ndarray
            The start state of every copy (the first one alone when ``size`` is None).
        """
        rng = check_rng(rng)
        n = 1 if size is None else int(size)
        self.copies = [copy.deepcopy(self.template) for _ in range(n)]
        self.truncated = np.zeros(n, dtype=bool)
        seeds = rng.integers(2**31, size=n)
        pairs = zip(self.copies, seeds, strict=True)
        states = self._states([env.reset(seed=int(seed))[0] for env, seed in pairs])
        return states if size is not None else states[0]

    def reset_runs(self, next_state: np.ndarray, done: np.ndarray, rng: Any) -> np.ndarray:
        """Reset the copies of the runs in ``done``; the others keep ``next_state``.

        Parameters
        ----------
        next_state : ndarray, shape (runs,) or (runs, d)
            The states the copies reached.
        done : ndarray of bool, shape (runs,)
            Which copies start a new episode.
        rng : numpy.random.Generator
            Unused: a copy's own generator, seeded at :meth:`reset`, draws its start state.

        Returns
        -------
        ndarray
            The states to act from next.
        """
        s = np.array(next_state, copy=True)
        runs = np.flatnonzero(done)
        if runs.size:
            s[runs] = self._states([self.copies[i].reset()[0] for i in runs])
        return s

    def step(self, s: np.ndarray, a: np.ndarray, rng: Any = None) -> Step:
        """Step every copy with its action.

        Parameters
        ----------
        s : ndarray, shape (runs,) or (runs, d)
            The copies' current states (they are kept by the copies themselves).
        a : ndarray of int, shape (runs,)
            One action per copy.
        rng : object
            Unused: each copy draws from its own generator.

        Returns
        -------
        Step
            Next states, rewards and terminated flags; ``self.truncated`` holds the copies
            that their own time limit cut short.
        """
        results = [env.step(int(action)) for env, action in zip(self.copies, a, strict=True)]
        s_next, r, terminated, truncated, _ = zip(*results, strict=True)
        self.truncated = np.asarray(truncated, dtype=bool)
        return Step(
            self._states(s_next), np.asarray(r, dtype=float), np.asarray(terminated, dtype=bool)
        )


class GymDiscrete(_GymCopies):
    """Copies of a gymnasium environment with Discrete observations: a DiscreteSimulator.

    Parameters
    ----------
    env : gymnasium.Env
        An environment with ``Discrete`` observation and action spaces.
    """

    def __init__(self, env: gym.Env):
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Discrete):
            raise TypeError(f"GymDiscrete needs a Discrete observation space, got {space}")
        self.n_states = int(space.n)
        self.allowed = np.ones((self.n_states, self.n_actions), bool)
        self.state_labels = tuple(range(self.n_states))
        self.action_labels = tuple(range(self.n_actions))

    def _states(self, observations: Sequence[Any]) -> np.ndarray:
        return np.asarray(observations, dtype=np.int64)


class GymBox(_GymCopies):
    """Copies of a gymnasium environment with Box observations: a ContinuousSimulator.

    States are (runs, d) float arrays, ``low`` and ``high`` the observation bounds.

    Parameters
    ----------
    env : gymnasium.Env
        An environment with a one-dimensional ``Box`` observation space and Discrete actions.
    """

    def __init__(self, env: gym.Env):
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise TypeError(f"a Box observation space must be one-dimensional, got {space}")
        self.low = np.asarray(space.low, dtype=float)
        self.high = np.asarray(space.high, dtype=float)

    def _states(self, observations: Sequence[Any]) -> np.ndarray:
        return np.asarray(observations, dtype=float).reshape(len(observations), -1)


def gym_batch(env: gym.Env) -> GymDiscrete | GymBox:
    """Independent copies of a gymnasium environment as a batched simulator.

    Parameters
    ----------
    env : gymnasium.Env
        An environment with Discrete actions and Discrete or Box observations.

    Returns
    -------
    GymDiscrete or GymBox
        A :class:`~rlbook._typing.DiscreteSimulator` for Discrete observations, a
        :class:`~rlbook._typing.ContinuousSimulator` for Box ones.
    """
    space = env.observation_space
    if isinstance(space, gym.spaces.Discrete):
        return GymDiscrete(env)
    if isinstance(space, gym.spaces.Box):
        return GymBox(env)
    raise TypeError(
        f"rlbook learns on Discrete or Box observations; this environment's observation "
        f"space is {space}"
    )
