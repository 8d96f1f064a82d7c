"""Step-size sweeps on the random walk, shared by the prediction figures of chapters 7 and 12.

Figures 7.2, 12.3, 12.6 and 12.8 (and ``traces-compared``) each draw, for a few settings of
n or lambda, the RMS error over the 19 states of the walk, averaged over its first 10
episodes and 100 runs, against the step size alpha. :func:`step_size_sweep` computes one
such curve per run; :func:`draw_sweep` draws the mean curves with the book's clipped axes.

Common random numbers: the episodes of a prediction method depend only on the seed (its
policy is fixed and every method of :mod:`rlbook.td` draws in the same order), so every
(alpha, setting) point restarts from one seed and sees the same episodes. The differences
between points are then differences between the methods, not between the episodes drawn,
and the curves are smooth.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes

from rlbook import dp, envs
from rlbook import policy as pol
from rlbook._validation import RNGLike
from rlbook.mdp import FiniteMDP

#: The step sizes of the sweeps: 0 (the initial values' error, no call needed), small steps
#: where the curves of large n or lambda have their minimum, then 0.1 apart up to 1.
#: Laid out as a row of numbers (so ``fmt: skip``), not one a line.
SWEEP_ALPHAS = (0.0, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6,
                0.7, 0.8, 0.9, 1.0)  # fmt: skip

#: The y range of the book's sweep figures; larger errors (and inf/nan) leave the axes.
SWEEP_YLIM = (0.25, 0.55)


def walk_19() -> tuple[FiniteMDP, np.ndarray, np.ndarray]:
    """The 19-state random walk of Example 7.1 (rewards -1 and +1), pi and v_pi.

    Returns
    -------
    (FiniteMDP, ndarray, ndarray)
        The walk, the equiprobable policy (S, A) and its exact values (S,), -0.9 .. 0.9.
    """
    mdp = envs.make("random-walk", n=19, rewards=(-1.0, 1.0))
    pi = pol.uniform(mdp)
    return mdp, pi, dp.exact_policy_evaluation(mdp, pi).V


def step_size_sweep(
    method: Callable[..., Any],
    mdp: FiniteMDP,
    policy: np.ndarray,
    v_true: np.ndarray,
    *,
    alphas: Sequence[float],
    episodes: int,
    runs: int,
    rng: RNGLike,
    **params: Any,
) -> np.ndarray:
    """Each run's RMS error over the non-terminal states, averaged over its episodes, per alpha.

    The error after episode k is sqrt(mean_s (V_k(s) - v_pi(s))^2) over the non-terminal
    states; a run's point is the mean of it over k = 1 .. ``episodes``. alpha = 0 leaves V at
    its initial values, so that point is their error, computed without a call (the methods
    take alpha in (0, 1]). A diverging setting gives inf or nan, kept as they are.

    Parameters
    ----------
    method : callable
        A prediction method of :mod:`rlbook.td`, e.g. ``rl.td.n_step_prediction``.
    mdp : FiniteMDP
        The environment.
    policy : array, shape (S, A)
        The policy evaluated.
    v_true : array, shape (S,)
        Its exact values.
    alphas : sequence of float
        The step sizes, in [0, 1].
    episodes : int
        Episodes per run, whose errors are averaged.
    runs : int
        Independent runs at each step size.
    rng : None, int, numpy.random.Generator or numpy.random.SeedSequence
        Passed unchanged to every call: a seed (not a Generator) gives every call the same
        episodes.
    **params
        The method's other keywords (``n``, ``lam``, ``trace``, ``initial``, ...).

    Returns
    -------
    ndarray, shape (runs, len(alphas))
        The average RMS error of every run at every step size.
    """
    states = ~np.asarray(mdp.terminal, dtype=bool)
    errors = np.empty((runs, len(alphas)))
    for j, alpha in enumerate(alphas):
        if alpha == 0:
            V = np.broadcast_to(np.asarray(params.get("initial", 0.0), dtype=float), v_true.shape)
            errors[:, j] = np.sqrt(np.mean((V - v_true)[states] ** 2))
            continue
        result = method(mdp, policy, episodes=episodes, alpha=alpha, runs=runs, rng=rng, **params)
        with np.errstate(over="ignore", invalid="ignore"):  # diverged: inf and nan as data
            errors[:, j] = result.rms_error(v_true, states)[:, 1:].mean(axis=1)
    return errors


def draw_sweep(
    ax: Axes,
    alphas: Sequence[float],
    rms: np.ndarray,
    labels: Sequence[str],
    *,
    ylim: tuple[float, float] = SWEEP_YLIM,
) -> None:
    """Draw mean error curves against alpha, clipped to ``ylim`` as in the book.

    Points above the axes leave them (a line that diverges runs off the top); inf and nan
    points are gaps. The numbers are not changed. The bottom of ``ylim`` is lowered (by
    0.05s) when a curve's minimum lies below it, so that no minimum is cut off. The legend
    is left to the caller.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to draw on.
    alphas : sequence of float
        The step sizes (the x axis).
    rms : ndarray, shape (curves, len(alphas))
        The mean errors of each curve.
    labels : sequence of str
        The legend label of each curve.
    ylim : (float, float)
        The y range shown.
    """
    colors = [f"C{i % 10}" for i in range(len(labels))]
    for curve, label, color in zip(rms, labels, colors, strict=True):
        shown = np.where(np.isfinite(curve), curve, np.nan)
        ax.plot(alphas, shown, label=label, color=color, marker=".", markersize=4)
    lowest = np.nanmin(np.where(np.isfinite(rms), rms, np.nan), initial=ylim[0])
    ax.set_xlim(0, max(alphas))
    ax.set_ylim(min(ylim[0], np.floor(lowest / 0.05) * 0.05), ylim[1])
    ax.set_xlabel(r"$\alpha$")
    ax.grid(alpha=0.3)
