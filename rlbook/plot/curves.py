"""Learning curves: the mean over runs with a confidence band, one result or several compared.

Results know what they measure, so they also name the axes and number the episodes right:
the return of episode i is point i (1..N), while a prediction's history starts at 0, before
any episode.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.lines import Line2D

from rlbook.plot._common import as_float, axes_or_new
from rlbook.results import (
    ActorCriticResult,
    BanditResult,
    ControlResult,
    PredictionResult,
    Result,
)

#: Quantiles of the mean curves that set robust y-limits: an outlying early episode (the
#: first cliff episode, -1700) falls off the axes instead of flattening the curve.
ROBUST_QUANTILES = (0.02, 0.98)
#: Only a range of the curves this many times wider than that of the quantiles is clipped
#: (about 20 for the cliff's first episodes; under 4 for the rise of a bandit's reward).
OUTLIER_RATIO = 5.0
#: A parameter study's y range ends this many interquartile ranges above the third quartile.
FENCE = 3.0
#: The gid of the mean curves that :func:`fit_limits` fits the y-limits to.
CURVE_GID = "learning-curve"


def mean_and_band(
    values: np.ndarray, *, level: float = 0.95
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs (axis 0) and a normal-approximation confidence band of the mean.

    Parameters
    ----------
    values : array, shape (runs, points) or (points,)
        One curve per run; a 1-d array is a single run.
    level : float
        Confidence level of the band, in (0, 1): mean +- z * (standard error of the mean).

    Returns
    -------
    (ndarray, ndarray, ndarray), each of shape (points,)
        ``(mean, low, high)``; with one run the band collapses onto the mean.
    """
    from scipy.stats import norm

    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[None]
    mean = values.mean(axis=0)
    runs = values.shape[0]
    if runs < 2:
        return mean, mean, mean
    half = norm.ppf(0.5 + level / 2) * values.std(axis=0, ddof=1) / np.sqrt(runs)
    return mean, mean - half, mean + half


class _Curve(NamedTuple):
    """What one learning curve draws, and what a result says about its axes."""

    values: np.ndarray  # (runs, points) or (points,)
    x: np.ndarray  # (points,)
    xlabel: str | None
    ylabel: str | None
    label: str | None


def _curve(values: object, x: object, v_true: object, who: str) -> _Curve:
    """The curve of an array or a result: episodes from 1 for returns, from 0 for errors."""
    xlabel = ylabel = label = None
    first = 1  # the return of episode i (or the reward of step i) is point i
    if isinstance(values, PredictionResult):
        if v_true is None:
            raise ValueError(
                f"{who}: a PredictionResult's learning curve is its RMS error against the "
                f"true values: pass v_true, e.g. rl.dp.exact_policy_evaluation(mdp, pi).V"
            )
        S = values.history.shape[-1]
        truth = as_float("v_true", v_true, who)
        if truth.shape != (S,):
            raise ValueError(f"{who}: v_true must have shape (S,) = ({S},), got {truth.shape}")
        data = values.rms_error(truth)
        first = 0  # history[0] is before any episode
        xlabel, ylabel, label = "episodes played", "RMS error", values.method
    elif v_true is not None:
        raise ValueError(f"{who}: v_true is for a PredictionResult's RMS error curve")
    elif isinstance(values, (ControlResult, ActorCriticResult)):
        data = np.asarray(values.returns, dtype=float)
        xlabel, ylabel, label = "episode", "return (sum of rewards)", values.method
    elif isinstance(values, BanditResult):
        data = np.asarray(values.rewards, dtype=float)
        xlabel, ylabel, label = "step", "average reward", values.method
    elif isinstance(values, Result):
        raise ValueError(
            f"{who}: a {type(values).__name__} has no learning curve; give an array (runs, "
            f"points), a ControlResult, an ActorCriticResult, a BanditResult, or a "
            f"PredictionResult with v_true"
        )
    else:
        data = as_float("values", values, who)
    if data.ndim not in (1, 2) or data.shape[-1] == 0:
        raise ValueError(
            f"{who}: values must have shape (runs, points) or (points,), got {data.shape}"
        )
    points = data.shape[-1]
    if x is None:
        xs = np.arange(first, first + points)
    else:
        xs = as_float("x", x, who)
        if xs.shape != (points,):
            raise ValueError(
                f"{who}: x must have one abscissa per point, shape ({points},), got {xs.shape}"
            )
    return _Curve(data, xs, xlabel, ylabel, label)


def _draw(
    ax: Axes, curve: _Curve, label: str | None, level: float | None, color: str | None
) -> tuple[Line2D, PolyCollection | None]:
    mean, low, high = mean_and_band(curve.values, level=level or 0.95)
    (line,) = ax.plot(curve.x, mean, label=label, color=color, gid=CURVE_GID)
    band = None
    if level is not None:
        band = ax.fill_between(curve.x, low, high, color=line.get_color(), alpha=0.25, linewidth=0)
    return line, band


def _label_axes(ax: Axes, curves: Sequence[_Curve]) -> None:
    """The results' axis labels ("episode", "return"...), where the axes have none yet."""
    kinds = {(c.xlabel, c.ylabel) for c in curves if c.xlabel is not None}
    if len(kinds) > 1:
        names = " and ".join(sorted(f"{y} per {x}" for x, y in kinds))
        raise ValueError(f"learning_curves: these curves measure different things: {names}")
    if kinds:
        ((xlabel, ylabel),) = kinds
        if not ax.get_xlabel():
            ax.set_xlabel(xlabel)
        if not ax.get_ylabel() and ylabel:
            ax.set_ylabel(ylabel)


def fit_limits(ax: Axes, *, rule: str = "quantiles") -> None:
    """Limits: x from the first to the last point, y robust to outlying points, with a note.

    The limits cover every curve drawn on ``ax`` so far with the gid ``CURVE_GID`` (the
    learning curves, and the curves of ``rlbook sweep --plot``), with a tenth of their
    span added. Outlying points leave the axes, and a note above them says how far the
    curves go beyond:

    * ``"quantiles"`` (a learning curve: hundreds of points): y spans the curves' range
      unless it is over ``OUTLIER_RATIO`` times the span between their
      ``ROBUST_QUANTILES`` (the cliff's first episode); then it is that span;
    * ``"fence"`` (a parameter study: a few points per curve, minima that matter): y spans
      from the lowest point up to the third quartile plus ``FENCE`` interquartile ranges
      (a setting that diverges runs off the top).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes whose limits are set.
    rule : {"quantiles", "fence"}
        Which points count as outlying.
    """
    if rule not in ("quantiles", "fence"):
        raise ValueError(f"rule must be 'quantiles' or 'fence', got {rule!r}")
    lines = [line for line in ax.get_lines() if line.get_gid() == CURVE_GID]
    xs = np.concatenate([np.asarray(line.get_xdata(), dtype=float) for line in lines])
    ys = np.concatenate([np.asarray(line.get_ydata(), dtype=float) for line in lines])
    ys = ys[np.isfinite(ys)]
    if xs.max() > xs.min():
        ax.set_xlim(xs.min(), xs.max())
    for text in [t for t in ax.texts if t.get_gid() == "clip-note"]:
        text.remove()
    if not ys.size:
        return
    low, high = ys.min(), ys.max()
    if rule == "fence":
        q1, q3 = np.quantile(ys, (0.25, 0.75))
        high = min(high, q3 + FENCE * (q3 - q1)) if q3 > q1 else high
    else:
        lo, hi = np.quantile(ys, ROBUST_QUANTILES)
        if high - low > OUTLIER_RATIO * (hi - lo):
            low, high = lo, hi
    pad = 0.1 * (high - low) or 0.1 * abs(high) or 0.1
    low, high = low - pad, high + pad
    ax.set_ylim(low, high)
    if ys.min() < low or ys.max() > high:
        note = f"y clipped to [{low:.3g}, {high:.3g}]; the mean curves span [{ys.min():.4g}, "
        note += f"{ys.max():.4g}]"
        ax.text(
            1.0,
            1.01,
            note,
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=7,
            color="0.35",
            gid="clip-note",
        )


def learning_curve(
    values: np.ndarray | Result,
    x: Sequence[float] | np.ndarray | None = None,
    *,
    ax: Axes | None = None,
    label: str | None = None,
    level: float | None = 0.95,
    color: str | None = None,
    v_true: np.ndarray | None = None,
    robust: bool | None = None,
) -> tuple[Line2D, PolyCollection | None]:
    """Plot the mean over runs of ``values`` (runs, points) with a confidence band.

    To compare several results on one axes, with a legend, use :func:`learning_curves`.

    Parameters
    ----------
    values : array, shape (runs, points) or (points,), or a result
        One curve per run (returns per episode, reward per step, error per alpha, ...), or
        a result, which also names the axes: a ControlResult or ActorCriticResult (its
        ``returns``, episodes 1..N), a BanditResult (``rewards``, steps 1..N) or a
        PredictionResult with ``v_true`` (its RMS error after 0..N episodes).
    x : array, shape (points,), optional
        The abscissae; by default 1..points (point i is episode i's return), or 0..N for a
        PredictionResult (point 0 is before any episode). A curve of values recorded
        before the first episode too, such as ``rms_error``'s, needs ``x=np.arange(N + 1)``.
    ax : matplotlib.axes.Axes, optional
        The axes to draw on; a new figure's axes by default.
    label : str, optional
        Legend label of the mean line; a result's method name by default, else none.
    level : float or None
        Confidence level of the band around the mean; None draws no band.
    color : str, optional
        Colour of the line and its band; matplotlib's next colour by default.
    v_true : array, shape (S,), optional
        The true state values, for a PredictionResult: its curve is
        ``values.rms_error(v_true)``, the RMS error over the non-terminal states (the book's rule).
    robust : bool, optional
        Fit the limits to the learning curves on the axes: x from the first to the last
        point, y to the curves' range unless one outlying stretch (the first cliff episodes
        near -1700) would flatten the rest, in which case y covers the 2% to 98% quantiles
        of the mean curves and a note above the axes gives the clipped range. By default on
        for a result and off for an array (matplotlib's own limits).

    Returns
    -------
    (Line2D, PolyCollection or None)
        The mean line and the band.
    """
    if isinstance(values, (list, tuple, Mapping)):
        items = values.values() if isinstance(values, Mapping) else values
        if any(isinstance(item, Result) for item in items):
            raise ValueError(
                "learning_curve draws one curve; to compare several results on one axes "
                "with a legend, call rl.plot.learning_curves([result1, result2, ...])"
            )
    curve = _curve(values, x, v_true, "learning_curve")
    ax = axes_or_new(ax)
    drawn = _draw(ax, curve, curve.label if label is None else label, level, color)
    _label_axes(ax, [curve])
    fit = isinstance(values, Result) if robust is None else robust
    if fit:
        fit_limits(ax)
    return drawn


def _format(value: object) -> str:
    """A hyperparameter for a legend: numbers as %g, one per-run array as its values' range."""
    if isinstance(value, np.ndarray) and value.size:
        if np.all(value == value.flat[0]):
            return _format(value.flat[0].item())
        if np.issubdtype(value.dtype, np.number):
            return f"{value.min():g}..{value.max():g} per run"
    if isinstance(value, (float, np.floating)) or (
        isinstance(value, (int, np.integer)) and not isinstance(value, bool)
    ):
        return f"{value:g}"
    return str(value)


def _result_labels(items: Sequence[object]) -> tuple[list[str], str]:
    """Each curve's label (method and the hyperparameters that differ), and the shared ones.

    Hyperparameters that every result has with one value go in the legend's title; those
    that every result has with different values go in the labels; a method's own ones
    (Sarsa's ``lam`` beside Q-learning) are left out, the method's name says enough.
    """
    params = [
        {k: _format(v) for k, v in getattr(item, "params", {}).items()}
        if isinstance(item, Result)
        else None
        for item in items
    ]
    given = [p for p in params if p is not None]
    shared = [k for k in given[0] if all(k in p for p in given)] if given else []
    common = [k for k in shared if len({p[k] for p in given}) == 1]
    differ = [k for k in shared if k not in common]
    labels = []
    for i, (item, p) in enumerate(zip(items, params, strict=True)):
        if p is None:
            labels.append(f"curve {i + 1}")
            continue
        label = str(getattr(item, "method", "") or type(item).__name__)
        if differ:
            label += " (" + ", ".join(f"{k}={p[k]}" for k in differ) + ")"
        labels.append(label)
    for i, label in enumerate(labels):
        if labels.count(label) > 1:
            seed = getattr(items[i], "seed", None)
            labels[i] = f"{label}, seed {seed}" if seed is not None else f"{label} #{i + 1}"
    title = ", ".join(f"{k}={given[0][k]}" for k in common if given[0][k] != "None")
    return labels, title


def learning_curves(
    curves: Sequence[np.ndarray | Result] | Mapping[str, np.ndarray | Result],
    x: Sequence[float] | np.ndarray | None = None,
    *,
    ax: Axes | None = None,
    level: float | None = 0.95,
    v_true: np.ndarray | None = None,
    robust: bool = True,
) -> list[tuple[Line2D, PolyCollection | None]]:
    """Compare learning curves on one axes: the mean of each over its runs, bands, a legend.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import rlbook as rl
    >>> cliff = rl.envs.make("cliff-walking")
    >>> safe = rl.td.sarsa(cliff, episodes=50, alpha=0.5, epsilon=0.1, runs=5, rng=1)
    >>> bold = rl.td.q_learning(cliff, episodes=50, alpha=0.5, epsilon=0.1, runs=5, rng=1)
    >>> [line.get_label() for line, band in rl.plot.learning_curves([safe, bold])]
    ['sarsa', 'q_learning']

    Parameters
    ----------
    curves : sequence of results or arrays, or a mapping from labels to them
        What :func:`learning_curve` takes, several times. Results are labelled by their
        method and the hyperparameters that differ between them; those they share title
        the legend. Arrays in a sequence are "curve 1", "curve 2"...; a mapping's keys are
        the labels.
    x : array, shape (points,), optional
        The abscissae of every curve; by default each curve's own (see
        :func:`learning_curve`).
    ax : matplotlib.axes.Axes, optional
        The axes to draw on; a new figure's axes by default.
    level : float or None
        Confidence level of the bands; None draws none.
    v_true : array, shape (S,), optional
        The true state values, for the PredictionResults among ``curves`` (RMS error).
    robust : bool
        Fit the limits to the curves, robust to an outlying stretch, with a note of what is
        clipped (see :func:`learning_curve`); False keeps matplotlib's limits.

    Returns
    -------
    list of (Line2D, PolyCollection or None)
        The mean line and the band of each curve, in order.
    """
    who = "learning_curves"
    if isinstance(curves, (np.ndarray, Result)):
        raise ValueError(
            f"{who} compares several curves: give a list (or a dict label -> curve); one "
            f"{type(curves).__name__} is drawn by learning_curve"
        )
    if isinstance(curves, Mapping):
        items, labels, title = list(curves.values()), [str(k) for k in curves], ""
    else:
        items = list(curves)
        labels, title = _result_labels(items)
    if not items:
        raise ValueError(f"{who}: no curves given")
    parsed = [
        _curve(item, x, v_true if isinstance(item, PredictionResult) else None, who)
        for item in items
    ]
    ax = axes_or_new(ax)
    _label_axes(ax, parsed)
    drawn = [
        _draw(ax, curve, label, level, None) for curve, label in zip(parsed, labels, strict=True)
    ]
    ax.legend(title=title or None, fontsize="small", title_fontsize="small")
    if robust:
        fit_limits(ax)
    return drawn
