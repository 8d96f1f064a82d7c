"""Step-size sweeps on the random walk, shared by the prediction figures of chapters 7 and 12.

Figures 7.2, 12.3, 12.6 and 12.8 (and ``traces-compared``) each draw, for a few settings of
n or lambda, the RMS error over the 19 states of the walk, averaged over its first 10
episodes and 100 runs, against the step size alpha. :func:`step_size_sweep` computes one
such curve per run; :func:`draw_sweep` draws the mean curves with the book's clipped axes.

Each figure is one :func:`rlbook.experiment.sweep` per method, whose cells are packed along
the runs axis, so every (setting, alpha) point has its own independent runs. The episodes of a
prediction method depend only on the randomness (its policy is fixed and every method of
:mod:`rlbook.td` draws in the same order), so two sweeps with the same seed and alphas play
the same episodes in the same cells: the figures' equal settings (n = 1 and lambda = 0, true
online TD(lambda) and TD(lambda) at lambda = 0) agree exactly.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from rlbook import dp, envs, experiment
from rlbook import policy as pol
from rlbook._validation import RNGLike
from rlbook.figures import FigureResult
from rlbook.figures._seeds import shared_seed
from rlbook.mdp import FiniteMDP

#: The step sizes of the sweeps: 0 (the initial values' error, no call needed), small steps
#: where the curves of large n or lambda have their minimum, then 0.1 apart up to 1.
#: Laid out as a row of numbers (so ``fmt: skip``), not one a line.
SWEEP_ALPHAS = (0.0, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6,
                0.7, 0.8, 0.9, 1.0)  # fmt: skip

#: Settings (values of n or lambda) played in one lockstep call, every alpha of each. The same
#: number in every figure gives equal settings of two figures the same chunk, so the same
#: episodes (n = 1 of Figure 7.2 and lambda = 0 of Figure 12.6).
SETTINGS_PER_CALL = 2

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
    grid: Mapping[str, Sequence[Any]] | None = None,
    **params: Any,
) -> np.ndarray:
    """Each run's RMS error over the non-terminal states, averaged over its episodes.

    One :func:`rlbook.experiment.sweep` of ``method`` over ``grid`` x ``alphas``: the cells
    are packed along the runs axis, ``SETTINGS_PER_CALL`` settings of the grid (each with
    every alpha) in one lockstep call, so a whole figure is a few calls. The error
    after episode k is sqrt(mean_s (V_k(s) - v_pi(s))^2) over the non-terminal states; a
    run's point is the mean of it over k = 1 .. ``episodes``. alpha = 0 leaves V at its
    initial values, so that point is their error, computed without a call (the methods take
    alpha in (0, 1]). A diverging setting gives inf or nan, kept as they are.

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
        Independent runs at each point.
    rng : None, int, numpy.random.Generator or numpy.random.SeedSequence
        The sweep's seed. Sweeps with the same seed and alphas play the same episodes in the
        same cells, since every method of :mod:`rlbook.td` draws them in the same order (so
        ``n = 1`` of one sweep and ``lam = 0`` of another agree exactly).
    grid : mapping of str to sequence, optional
        The other swept parameters (``{"n": [1, 2, 4]}``), in front of alpha.
    **params
        The method's other keywords (``lam``, ``trace``, ``initial``, ...).

    Returns
    -------
    ndarray, shape (*grid shape, runs, len(alphas))
        The average RMS error of every run at every point.
    """
    grid = dict(grid or {})
    shape = tuple(len(values) for values in grid.values())
    states = ~np.asarray(mdp.terminal, dtype=bool)
    alphas = list(alphas)
    errors = np.empty((*shape, runs, len(alphas)))
    initial = np.broadcast_to(np.asarray(params.get("initial", 0.0), dtype=float), v_true.shape)
    zero = [j for j, alpha in enumerate(alphas) if alpha == 0]
    errors[..., zero] = np.sqrt(np.mean((initial - v_true)[states] ** 2))
    rest = [j for j, alpha in enumerate(alphas) if alpha != 0]
    if not rest:
        return errors
    study = experiment.sweep(
        method,
        mdp,
        grid={**grid, "alpha": [alphas[j] for j in rest]},
        runs=runs,
        rng=rng,
        chunk=SETTINGS_PER_CALL * len(rest),
        fields=["history"],
        policy=policy,
        episodes=episodes,
        **params,
    )
    history = study["history"][..., 1:, :][..., states]  # (*grid, alpha, runs, episodes, S')
    with np.errstate(over="ignore", invalid="ignore"):  # diverged: inf and nan as data
        rms = np.sqrt(np.mean((history - v_true[states]) ** 2, axis=-1)).mean(axis=-1)
    errors[..., rest] = np.moveaxis(rms, -2, -1)  # alpha last: (*grid, runs, alpha)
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


def sweep_figure(
    method: Callable[..., Any],
    setting: str,
    values: Sequence[Any],
    labels: Sequence[str],
    title: str,
    *,
    rng: RNGLike,
    runs: int,
    episodes: int,
    alphas: Sequence[float],
    **params: Any,
) -> FigureResult:
    """A sweep figure of the book: one curve of the mean error against alpha per setting.

    Parameters
    ----------
    method : callable
        A prediction method of :mod:`rlbook.td`.
    setting : str
        The parameter of the curves (``"n"`` or ``"lam"``).
    values : sequence
        Its values, one curve each.
    labels : sequence of str
        The legend label of each curve.
    title : str
        The start of the title (``"Figure 7.2: n-step TD"``).
    rng : None, int or numpy.random.Generator
        Seed or generator of the sweep's seed (shared by the sweep figures).
    runs : int
        Runs averaged at each point.
    episodes : int
        Episodes whose errors are averaged.
    alphas : sequence of float
        The step sizes, in [0, 1] (0: the error of the initial values).
    **params
        The method's other keywords (``trace``, ...).

    Returns
    -------
    FigureResult
        ``data``: ``setting`` (the values), ``alphas`` and ``rms`` (values, alphas), the mean
        errors.
    """
    mdp, pi, v_true = walk_19()
    rms = step_size_sweep(
        method,
        mdp,
        pi,
        v_true,
        grid={setting: values},
        alphas=alphas,
        episodes=episodes,
        runs=runs,
        rng=shared_seed(rng),
        **params,
    ).mean(axis=1)
    fig = Figure(figsize=(8.5, 5.2), layout="constrained")
    ax = fig.subplots()
    draw_sweep(ax, alphas, rms, labels)
    ax.set_ylabel(f"Average RMS error over 19 states\nand first {episodes} episodes")
    fig.legend(frameon=False, loc="outside right center")
    ax.set_title(f"{title} on the 19-state random walk ({runs} runs)")
    data = {setting: np.array(values), "alphas": np.array(alphas), "rms": rms}
    return FigureResult(fig, data)
