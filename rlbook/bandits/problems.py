"""Bandit problems: the k-armed testbed and the binary bandits (chapter 2).

A :class:`Bandit` is a small problem object, not a :class:`rlbook.FiniteMDP` (Gaussian
rewards are not a finite outcome table): how the true action values q*(a) of a batch of
independent runs are drawn at t = 1, how a reward is drawn for an action, and how q* moves
on a non-stationary task. The methods that play them are in :mod:`rlbook.bandits`, which
re-exports everything here (``rlbook.bandits.make("testbed")``).

Arrays of shape (runs, k) are made action-major (Fortran order: each action's values over
the runs contiguous), so that a max over the k actions is k - 1 elementwise operations on
long rows, many times faster than 2000 reductions of 10 numbers.

Examples
--------
>>> import rlbook as rl
>>> rl.bandits.make("binary-a")
Bandit('binary-a': 2 binary arms, success probabilities 0.1, 0.2)
>>> rl.bandits.make("testbd")
Traceback (most recent call last):
...
ValueError: unknown bandit problem 'testbd' (did you mean 'testbed'?); choose from ...
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from rlbook._registry import Registry
from rlbook._validation import (
    RNGLike,
    check_count,
    check_interval,
    check_probability,
    check_real,
    check_rng,
    check_runs,
    unknown_name,
)

__all__ = [
    "KINDS",
    "PROBLEMS",
    "Bandit",
    "binary",
    "binary_a",
    "binary_b",
    "builder",
    "describe",
    "make",
    "names",
    "testbed",
    "testbed_nonstationary",
]

#: The reward distributions: N(q*(a), 1), or 1 with probability q*(a) and 0 otherwise.
KINDS = ("gaussian", "binary")


def _table(n: int, k: int, value: float) -> np.ndarray:
    """An (n, k) array filled with ``value``, stored action-major."""
    return np.full((k, n), float(value)).T


def _check_p(p: Any) -> tuple[float, ...]:
    if p is None or isinstance(p, str) or np.ndim(p) != 1 or len(p) < 2:
        raise ValueError(f"p must be a sequence of at least 2 probabilities, got {p!r}")
    return tuple(check_probability(f"p[{i}]", x) for i, x in enumerate(p))


# ---------------------------------------------------------------------- the problem
@dataclasses.dataclass(frozen=True, repr=False)
class Bandit:
    """A k-armed bandit: how the true values q*(a) are drawn, rewarded and moved.

    Attributes
    ----------
    k : int
        The number of actions (arms), at least 2.
    kind : str
        ``"gaussian"``: R ~ N(q*(A), 1). ``"binary"``: R = 1 (success) with probability
        q*(A) = p[A], else 0 (failure).
    mean : float
        Gaussian: each run draws q*(a) ~ N(mean, 1); non-stationary: every q*(a) starts there.
    stationary : bool
        False: every q*(a) takes an independent N(0, walk_std^2) step after each time step.
    walk_std : float
        The standard deviation of that random walk, >= 0.
    p : tuple of float or None
        Binary bandits only: the success probability of each action.
    name : str
        The name :func:`make` knows it by.
    """

    k: int
    kind: str = "gaussian"
    mean: float = 0.0
    stationary: bool = True
    walk_std: float = 0.01
    p: tuple[float, ...] | None = None
    name: str = ""

    def __post_init__(self) -> None:
        """Check and normalise the fields (a ValueError or TypeError naming the one at fault)."""
        if self.kind not in KINDS:
            raise unknown_name("bandit kind", self.kind, KINDS)
        set_ = object.__setattr__.__get__(self)  # normalise the fields of a frozen dataclass
        set_("k", check_count("k", self.k, minimum=2))
        set_("mean", check_real("mean", self.mean))
        set_("walk_std", check_interval("walk_std", self.walk_std, 0.0, np.inf))
        if not isinstance(self.stationary, (bool, np.bool_)):
            raise TypeError(f"stationary must be True or False, got {self.stationary!r}")
        set_("stationary", bool(self.stationary))
        if self.kind == "gaussian":
            if self.p is not None:
                raise ValueError("p is for binary bandits; a gaussian bandit has p=None")
            return
        p = _check_p(self.p)
        set_("p", p)
        if self.k != len(p):
            raise ValueError(f"k={self.k} but p has {len(p)} probabilities")
        if not self.stationary:
            raise ValueError("a binary bandit is stationary: its p do not drift")

    def __repr__(self) -> str:
        """``Bandit('name': k kind arms, what the values are)``."""
        if self.kind == "binary":
            what = f"success probabilities {', '.join(f'{x:g}' for x in self.p or ())}"
        elif self.stationary:
            what = f"q*(a) ~ N({self.mean:g}, 1), stationary"
        else:
            what = f"q*(a) = {self.mean:g} at t = 1, random walk std {self.walk_std:g}"
        return f"Bandit({self.name!r}: {self.k} {self.kind} arms, {what})"

    def true_values(self, runs: int | None, rng: RNGLike = None) -> np.ndarray:
        """The true action values q*(a) at t = 1 of independent runs.

        Parameters
        ----------
        runs : int or None
            The number of runs; None gives one run without the leading axis.
        rng : None, int or numpy.random.Generator
            Randomness of the draw (only a stationary gaussian bandit draws).

        Returns
        -------
        ndarray, shape (runs, k) or (k,)
            q*(a) ~ N(mean, 1) if stationary, all ``mean`` if not; ``p`` for a binary bandit.
        """
        runs = check_runs(runs)
        n = 1 if runs is None else runs
        if self.kind == "binary":
            q = np.repeat(np.asarray(self.p)[:, None], n, axis=1).T
        elif self.stationary:
            q = self.mean + check_rng(rng).standard_normal((self.k, n)).T
        else:
            q = _table(n, self.k, self.mean)
        return q[0].copy() if runs is None else q

    def rewards(self, q: np.ndarray, a: np.ndarray, rng: RNGLike = None) -> np.ndarray:
        """One reward per run for the actions ``a``: N(q*(a), 1), or 1 w.p. q*(a) else 0.

        Parameters
        ----------
        q : array, shape (runs, k) or (k,)
            The true values q* in force, one row per run.
        a : array of int, shape (runs,)
            The action of each run (an int with a 1-d ``q``).
        rng : None, int or numpy.random.Generator
            Randomness of the rewards.

        Returns
        -------
        ndarray of float, the shape of ``a``
            The rewards R.
        """
        rng, a = check_rng(rng), np.asarray(a)
        mean = q[np.arange(a.shape[0]), a] if np.ndim(q) == 2 else np.asarray(q)[a]
        if self.kind == "binary":
            return (rng.random(a.shape) < mean).astype(float)
        return mean + rng.standard_normal(a.shape)

    def drift(self, q: np.ndarray, rng: RNGLike = None) -> np.ndarray:
        """q* one time step later: q*(a) + N(0, walk_std^2) for every a (Exercise 2.5).

        Parameters
        ----------
        q : array, shape (runs, k) or (k,)
            The true values q* in force.
        rng : None, int or numpy.random.Generator
            Randomness of the random walk.

        Returns
        -------
        ndarray, the shape of ``q``
            A new array (a copy of ``q`` for a stationary bandit).
        """
        q = np.asarray(q, dtype=float)
        if self.stationary:
            return q.copy()
        return q + self.walk_std * check_rng(rng).standard_normal(q.shape[::-1]).T

    def optimal_actions(self, q: np.ndarray) -> np.ndarray:
        """Which actions maximise q*(a) in each run (every maximiser).

        Parameters
        ----------
        q : array, shape (runs, k) or (k,)
            The true values q* in force.

        Returns
        -------
        ndarray of bool, the shape of ``q``
            True where q*(a) = max_b q*(b).
        """
        q = np.asarray(q)
        return q == q.max(axis=-1, keepdims=True)


def testbed(
    k: int = 10, *, mean: float = 0.0, stationary: bool = True, walk_std: float = 0.01
) -> Bandit:
    """The k-armed testbed: q*(a) ~ N(mean, 1), rewards N(q*(a), 1) (section 2.3).

    Parameters
    ----------
    k : int
        The number of arms.
    mean : float
        The mean of the true values q*(a) (4 in Figure 2.5).
    stationary : bool
        False: the q*(a) start equal at ``mean`` and take random walks (Exercise 2.5).
    walk_std : float
        The standard deviation of each random-walk step of a non-stationary testbed.

    Returns
    -------
    Bandit
        A gaussian bandit named "testbed" or "testbed-nonstationary".
    """
    name = "testbed" if stationary else "testbed-nonstationary"
    return Bandit(k, "gaussian", mean, stationary, walk_std, name=name)


def testbed_nonstationary(k: int = 10, *, mean: float = 0.0, walk_std: float = 0.01) -> Bandit:
    """The non-stationary testbed: q*(a) start equal and take random walks (Exercise 2.5).

    Parameters
    ----------
    k : int
        The number of arms.
    mean : float
        The common value of every q*(a) at t = 1.
    walk_std : float
        The standard deviation of the N(0, walk_std^2) step of each q*(a) at every step.

    Returns
    -------
    Bandit
        ``testbed(k, mean=mean, stationary=False, walk_std=walk_std)``.
    """
    return testbed(k, mean=mean, stationary=False, walk_std=walk_std)


def binary(p: tuple[float, ...] = (0.1, 0.2)) -> Bandit:
    """A binary bandit: action a succeeds (reward 1) with probability p[a] (1st ed., 2.4).

    Parameters
    ----------
    p : sequence of float
        The success probability of each action, in [0, 1]; at least two actions.

    Returns
    -------
    Bandit
        A binary bandit with k = len(p).
    """
    p = _check_p(p)
    return Bandit(len(p), "binary", p=p, name="binary")


def binary_a() -> Bandit:
    """Binary bandit task A: success probabilities 0.1 and 0.2 (1st ed., section 2.4).

    Returns
    -------
    Bandit
        ``binary((0.1, 0.2))`` named "binary-a".
    """
    return dataclasses.replace(binary((0.1, 0.2)), name="binary-a")


def binary_b() -> Bandit:
    """Binary bandit task B: success probabilities 0.8 and 0.9 (1st ed., section 2.4).

    Returns
    -------
    Bandit
        ``binary((0.8, 0.9))`` named "binary-b".
    """
    return dataclasses.replace(binary((0.8, 0.9)), name="binary-b")


#: Every named problem; the entries are the builders, whose keywords are the options.
PROBLEMS: Registry[Callable[..., Bandit]] = Registry(
    "bandit problem",
    (
        ("testbed", testbed),
        ("testbed-nonstationary", testbed_nonstationary),
        ("binary-a", binary_a),
        ("binary-b", binary_b),
        ("binary", binary),
    ),
)


def names() -> list[str]:
    """The names :func:`make` accepts, in the order of the chapter.

    Returns
    -------
    list of str
        The names in ``PROBLEMS``.
    """
    return PROBLEMS.names()


def builder(name: str) -> Callable[..., Bandit]:
    """The function that builds bandit problem ``name`` (its keywords are the options).

    Parameters
    ----------
    name : str
        A problem name, one of :func:`names`; anything else is a ValueError.

    Returns
    -------
    callable
        The builder in ``PROBLEMS``, e.g. :func:`testbed`.
    """
    return PROBLEMS.get(name)


def describe(name: str) -> str:
    """What problem ``name`` is: the first line of its builder's docstring.

    Parameters
    ----------
    name : str
        A problem name, one of :func:`names`.

    Returns
    -------
    str
        One line citing the book's section.
    """
    return PROBLEMS.describe(name)


def make(name: str, **options: Any) -> Bandit:
    """Build the bandit problem called ``name`` with its keyword ``options``.

    Parameters
    ----------
    name : str
        A problem name, one of :func:`names` ("testbed", "binary-a", ...).
    **options
        Keywords of the problem's :func:`builder` (e.g. ``k=5`` or ``mean=4``).

    Returns
    -------
    Bandit
        The problem; a ValueError with a "did you mean" for an unknown name or option.
    """
    return PROBLEMS.make(name, **options)
