"""Prediction figures of chapter 12: the lambda-return, TD(lambda) and true online TD(lambda).

Figures 12.3, 12.6 and 12.8 are step-size sweeps on the 19-state random walk (rewards -1 and
+1, values starting at 0): for each lambda, the RMS error over the 19 states, averaged over
the first 10 episodes and 100 runs, against alpha, on the book's clipped y range 0.25 ..
0.55. ``traces-compared`` puts the three kinds of trace of TD(lambda) side by side.

Each figure is one :func:`rlbook.experiment.sweep` (see :mod:`rlbook.figures._sweeps`): every
(lambda, alpha) point has its own runs, and equal settings of two figures play the same
episodes. A setting that diverges is kept as inf or nan in ``data``
and drawn as a line leaving the axes.

Examples
--------
>>> from rlbook.figures import ch12_traces as chapter12
>>> result = chapter12.td_lambda_random_walk(rng=0, runs=4, episodes=2, alphas=(0.0, 0.5))
>>> result.data["lam"].tolist()[:3], result.data["rms"].shape
([0.0, 0.4, 0.8], (8, 2))
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from rlbook import td
from rlbook._validation import RNGLike
from rlbook.engine.traces import bump  # the package's own trace rule, for the trace panel
from rlbook.figures import BookSize, FigureResult, FigureSpec
from rlbook.figures._seeds import shared_seed
from rlbook.figures._sweeps import SWEEP_ALPHAS, draw_sweep, step_size_sweep, sweep_figure, walk_19

#: The lambdas of Figures 12.3, 12.6 and 12.8.
FIGURE_12_LAMBDAS = (0.0, 0.4, 0.8, 0.9, 0.95, 0.975, 0.99, 1.0)

#: The kinds of eligibility trace compared, in the order drawn.
TRACE_KINDS = ("accumulating", "replacing", "dutch")

#: The time steps at which the one state of the trace panel is visited, out of 30.
TRACE_VISITS = (2, 5, 6, 7, 13, 14, 15, 16, 24)


def _lambda_sweep(
    method: Callable[..., Any],
    number: str,
    name: str,
    *,
    rng: RNGLike,
    runs: int,
    episodes: int,
    alphas: tuple[float, ...],
    **params: Any,
) -> FigureResult:
    """The sweep of ``method`` over FIGURE_12_LAMBDAS x ``alphas``, drawn as Figure ``number``."""
    return sweep_figure(
        method,
        "lam",
        FIGURE_12_LAMBDAS,
        [rf"$\lambda = {lam:g}$" for lam in FIGURE_12_LAMBDAS],
        f"Figure {number}: {name}",
        rng=rng,
        runs=runs,
        episodes=episodes,
        alphas=alphas,
        **params,
    )


def lambda_return_random_walk(
    *,
    rng: RNGLike = None,
    runs: int = 100,
    episodes: int = 10,
    alphas: tuple[float, ...] = SWEEP_ALPHAS,
) -> FigureResult:
    """Figure 12.3: the offline lambda-return algorithm, error against alpha for each lambda.

    The updates of an episode are made at its end, in turn, towards the lambda-returns
    computed from the values of its start (:func:`rlbook.td.lambda_return_prediction`).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator of the sweep's seed (shared by the sweep figures).
    runs : int
        Runs averaged at each point (100 in the book).
    episodes : int
        Episodes whose errors are averaged (the first 10 in the book).
    alphas : tuple of float
        The step sizes, in [0, 1] (0: the error of the initial values).

    Returns
    -------
    FigureResult
        ``data``: ``lam`` (8,), ``alphas`` (A,) and ``rms`` (8, A), the mean errors.
    """
    return _lambda_sweep(
        td.lambda_return_prediction,
        "12.3",
        "the offline λ-return algorithm",
        rng=rng,
        runs=runs,
        episodes=episodes,
        alphas=alphas,
    )


def td_lambda_random_walk(
    *,
    rng: RNGLike = None,
    runs: int = 100,
    episodes: int = 10,
    alphas: tuple[float, ...] = SWEEP_ALPHAS,
) -> FigureResult:
    """Figure 12.6: online TD(lambda) with accumulating traces, error against alpha.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator of the sweep's seed (shared by the sweep figures).
    runs : int
        Runs averaged at each point (100 in the book).
    episodes : int
        Episodes whose errors are averaged (the first 10 in the book).
    alphas : tuple of float
        The step sizes, in [0, 1] (0: the error of the initial values).

    Returns
    -------
    FigureResult
        ``data``: ``lam`` (8,), ``alphas`` (A,) and ``rms`` (8, A), the mean errors.
    """
    return _lambda_sweep(
        td.prediction,
        "12.6",
        "TD(λ) with accumulating traces",
        rng=rng,
        runs=runs,
        episodes=episodes,
        alphas=alphas,
        trace="accumulating",
    )


def true_online_random_walk(
    *,
    rng: RNGLike = None,
    runs: int = 100,
    episodes: int = 10,
    alphas: tuple[float, ...] = SWEEP_ALPHAS,
) -> FigureResult:
    """Figure 12.8: true online TD(lambda) (= the online lambda-return), error against alpha.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator of the sweep's seed (shared by the sweep figures).
    runs : int
        Runs averaged at each point (100 in the book).
    episodes : int
        Episodes whose errors are averaged (the first 10 in the book).
    alphas : tuple of float
        The step sizes, in [0, 1] (0: the error of the initial values).

    Returns
    -------
    FigureResult
        ``data``: ``lam`` (8,), ``alphas`` (A,) and ``rms`` (8, A), the mean errors.
    """
    return _lambda_sweep(
        td.true_online_prediction,
        "12.8",
        "true online TD(λ)",
        rng=rng,
        runs=runs,
        episodes=episodes,
        alphas=alphas,
    )


def trace_over_time(
    visits: tuple[int, ...], steps: int, *, decay: float, alpha: float
) -> np.ndarray:
    """The trace of one state visited at ``visits``, for each kind, with rlbook's trace rule.

    Every step decays the trace, z <- gamma lam z, then a visit bumps it as
    :func:`rlbook.td.prediction` does (accumulating: z + 1; replacing: 1; dutch:
    (1 - alpha) z + 1).

    Parameters
    ----------
    visits : tuple of int
        The time steps at which the state is visited, in 0 .. steps - 1.
    steps : int
        The number of time steps.
    decay : float
        gamma lam, the factor of every step.
    alpha : float
        The step size of the dutch trace.

    Returns
    -------
    ndarray, shape (3, steps)
        z_t after the step at time t, for TRACE_KINDS in order.
    """
    z = np.zeros(len(TRACE_KINDS))
    out = np.empty((len(TRACE_KINDS), steps))
    for t in range(steps):
        z *= decay
        if t in visits:
            for k, kind in enumerate(TRACE_KINDS):
                z[k] = bump(z[k], kind, alpha)
        out[:, t] = z
    return out


def traces_compared(
    *,
    rng: RNGLike = None,
    runs: int = 100,
    episodes: int = 10,
    lam: float = 0.9,
    alphas: tuple[float, ...] = SWEEP_ALPHAS,
) -> FigureResult:
    """Accumulating, replacing and dutch traces: TD(lambda) on the walk, and the traces.

    Left: the sweep of Figure 12.6 at one lambda for online TD(lambda) with each kind of
    trace (section 12.5), with true online TD(lambda) (dashed, black), whose trace is the
    dutch one but whose update has two more terms. Right: how each trace of one state,
    visited at ``TRACE_VISITS``, evolves with gamma lam = 0.8 (dutch: alpha = 0.5).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator of the sweep's seed (shared by the sweep figures).
    runs : int
        Runs averaged at each point.
    episodes : int
        Episodes whose errors are averaged.
    lam : float
        The lambda of the sweep, in [0, 1].
    alphas : tuple of float
        The step sizes, in [0, 1] (0: the error of the initial values).

    Returns
    -------
    FigureResult
        ``data``: ``alphas`` (A,), ``rms`` (3, A), the mean errors of TRACE_KINDS in order,
        ``true_online_rms`` (A,); ``visits`` and ``z`` (3, 30), the traces drawn on the right.
    """
    mdp, pi, v_true = walk_19()
    sweep: dict[str, Any] = {
        "alphas": alphas,
        "lam": lam,
        "episodes": episodes,
        "runs": runs,
        "rng": shared_seed(rng),
    }
    rms = np.stack(
        [
            step_size_sweep(td.prediction, mdp, pi, v_true, trace=kind, **sweep).mean(axis=0)
            for kind in TRACE_KINDS
        ]
    )
    true_online = step_size_sweep(td.true_online_prediction, mdp, pi, v_true, **sweep)
    true_online = true_online.mean(axis=0)
    fig = Figure(figsize=(13, 4.8), layout="constrained")
    left, right = fig.subplots(1, 2)
    draw_sweep(left, alphas, rms, [f"TD(λ), {kind}" for kind in TRACE_KINDS])
    left.plot(
        alphas,
        np.where(np.isfinite(true_online), true_online, np.nan),
        "k--",
        label="true online TD(λ)",
    )
    left.set_ylabel(f"Average RMS error over 19 states\nand first {episodes} episodes")
    left.legend(frameon=False, loc="upper right")
    left.set_title(rf"Online TD(λ) with three traces, $\lambda = {lam:g}$ ({runs} runs)")
    steps = 30
    z = trace_over_time(TRACE_VISITS, steps, decay=0.8, alpha=0.5)
    for k, kind in enumerate(TRACE_KINDS):
        right.plot(
            np.arange(steps),
            z[k],
            marker=".",
            color=f"C{k}",
            label=kind + (r" ($\alpha = 0.5$)" if kind == "dutch" else ""),
        )
    right.vlines(TRACE_VISITS, -0.25, -0.05, color="k", linewidth=1.5, label="visits")
    right.axhline(0, color="0.6", linewidth=0.8)
    right.set_ylim(-0.3, None)
    right.set_xlabel("Time step")
    right.set_ylabel("Trace of the state, $z_t(s)$")
    right.legend(frameon=False, loc="upper left")
    right.set_title(r"The three traces of one state, $\gamma\lambda = 0.8$")
    fig.suptitle("Accumulating, replacing and dutch traces (sections 12.2 and 12.5)")
    data = {
        "alphas": np.array(alphas),
        "rms": rms,
        "true_online_rms": true_online,
        "visits": np.array(TRACE_VISITS),
        "z": z,
    }
    return FigureResult(fig, data)


#: The size of the book's sweeps (Figures 12.3, 12.6 and 12.8): the first 10 episodes, 100 runs.
SWEEPS = BookSize({"runs": 100, "episodes": 10})

FIGURES = (
    FigureSpec(
        "lambda-return-random-walk",
        "The offline lambda-return algorithm on the 19-state random walk",
        "Figure 12.3, section 12.1",
        lambda_return_random_walk,
        full={"runs": 100, "episodes": 10},
        quick={"runs": 30, "episodes": 10, "alphas": (0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0)},
        book=SWEEPS,
    ),
    FigureSpec(
        "td-lambda-random-walk",
        "TD(lambda) with accumulating traces on the 19-state random walk",
        "Figure 12.6, section 12.2",
        td_lambda_random_walk,
        full={"runs": 100, "episodes": 10},
        quick={"runs": 30, "episodes": 10, "alphas": (0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0)},
        book=SWEEPS,
    ),
    FigureSpec(
        "true-online-random-walk",
        "True online TD(lambda) on the 19-state random walk",
        "Figure 12.8, section 12.5",
        true_online_random_walk,
        full={"runs": 100, "episodes": 10},
        quick={"runs": 30, "episodes": 10, "alphas": (0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0)},
        book=SWEEPS,
    ),
    FigureSpec(
        "traces-compared",
        "Accumulating, replacing and dutch traces compared",
        "Sections 12.2 and 12.5",
        traces_compared,
        full={"runs": 100, "episodes": 10},
        quick={"runs": 30, "episodes": 10, "alphas": (0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0)},
        book=BookSize(
            {"runs": None, "episodes": None},
            "Not a figure of the book: the traces of sections 12.2 and 12.5 side by side.",
        ),
    ),
)
