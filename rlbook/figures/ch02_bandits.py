"""Figures of chapter 2: multi-armed bandits.

Each function calls the public API (``rl.bandits``, ``rl.plot``) and returns the Figure with
the numbers it drew. Every curve of a figure gets its own child generator
(``Generator.spawn``), so each curve has an independent stream and the whole figure is
reproducible from the one seed its spec declares. The parameter study of Figure 2.6 is one
:func:`rlbook.experiment.sweep` per method: its settings are packed along the runs axis of one
lockstep call, and each setting plays its own independent runs (its own problems of the
testbed). Curves are means over runs with a 95% confidence band
(:func:`rlbook.plot.learning_curve`); the ``data`` of each figure holds the mean curves, "%
optimal action" in percent as drawn.

Examples
--------
>>> from rlbook.figures import ch02_bandits as chapter2
>>> result = chapter2.epsilon_greedy(rng=0, runs=20, steps=50)
>>> result.data["epsilon"].tolist(), result.data["percent_optimal"].shape
([0.0, 0.01, 0.1], (3, 50))
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any, cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure

from rlbook import bandits, experiment, plot
from rlbook._validation import RNGLike
from rlbook.figures import BookSize, FigureResult, FigureSpec
from rlbook.figures._seeds import children

#: The exploration rates of Figure 2.2 (0 is the greedy method).
FIGURE_2_2_EPSILONS = (0.0, 0.01, 0.1)

#: The step sizes of Figure 2.5.
FIGURE_2_5_ALPHAS = (0.1, 0.4)

#: The temperatures of the softmax figure (section 2.3 of the 1st edition, Exercise 2.2).
SOFTMAX_TAUS = (0.01, 0.1, 0.3, 1.0)

#: The parameter grids of Figure 2.6, as powers of two: (method, parameter, lowest, highest).
FIGURE_2_6_GRIDS = (
    ("epsilon_greedy", "epsilon", -7, -2),
    ("gradient_bandit", "alpha", -5, 1),
    ("ucb", "c", -4, 2),
    ("optimistic", "initial", -2, 2),
)

#: The size of the book's testbed figures (Figures 2.2 to 2.6): 2000 runs of 1000 steps.
TESTBED = BookSize({"runs": 2000, "steps": 1000})

#: The two binary bandit tasks of the 1st edition's section 2.4: (name, success probabilities).
BINARY_TASKS = (("binary-a", (0.1, 0.2)), ("binary-b", (0.8, 0.9)))


def _two_panels(width: float = 7.5, height: float = 7.0) -> tuple[Figure, Axes, Axes]:
    """A figure with the book's two stacked panels: average reward over % optimal action."""
    fig = Figure(figsize=(width, height), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.set_ylabel("Average\nreward")
    bottom.set_ylabel("%\nOptimal\naction")
    bottom.set_xlabel("Steps")
    bottom.set_ylim(0, 100)
    for ax in (top, bottom):
        ax.yaxis.label.set_rotation(0)
        ax.yaxis.label.set_horizontalalignment("right")
    return fig, top, bottom


def _draw_runs(
    results: Sequence[bandits.BanditResult],
    labels: Sequence[str],
    *,
    reward: Axes | None,
    optimal: Axes | None,
) -> dict[str, np.ndarray]:
    """Draw each result's average reward and % optimal action; return both mean curves."""
    for result, label in zip(results, labels, strict=True):
        if reward is not None:
            plot.learning_curve(result.rewards, ax=reward, label=label)
        if optimal is not None:
            plot.learning_curve(100.0 * result.optimal, ax=optimal, label=label)
    for ax in (reward, optimal):
        if ax is not None:
            ax.legend(frameon=False)
            ax.set_xlim(0, results[0].rewards.shape[1])
    return {
        "average_reward": np.stack([r.average_reward for r in results]),
        "percent_optimal": 100.0 * np.stack([r.optimal_fraction for r in results]),
    }


def reward_distributions(*, rng: RNGLike = None, samples: int = 2000) -> FigureResult:
    """Figure 2.1: the reward distributions of one problem of the 10-armed testbed.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator of the problem's true values and of the reward samples.
    samples : int
        Rewards drawn from each action to show its distribution N(q*(a), 1).

    Returns
    -------
    FigureResult
        ``data``: ``q_star`` (10,), the true values, and ``samples`` (samples, 10), the
        rewards drawn from each action.
    """
    problem_rng, reward_rng = children(rng, 2)
    problem = bandits.make("testbed")
    q_star = problem.true_values(1, problem_rng)[0]
    k = q_star.size
    q = np.broadcast_to(q_star, (samples, k))
    drawn = np.stack(
        [problem.rewards(q, np.full(samples, a), reward_rng) for a in range(k)], axis=1
    )
    fig = Figure(figsize=(8, 4.8), layout="constrained")
    ax = fig.subplots()
    actions = np.arange(1, k + 1)
    parts = ax.violinplot(drawn, positions=actions, widths=0.8, showextrema=False)
    # matplotlib's stubs type "bodies" as one Collection; it is the list of the violins
    for body in cast("list[PolyCollection]", parts["bodies"]):
        body.set_facecolor("0.6")
        body.set_edgecolor("0.3")
        body.set_alpha(0.7)
    ax.hlines(q_star, actions - 0.35, actions + 0.35, color="k", linewidth=1.5)
    for a, value in zip(actions, q_star, strict=True):
        ax.annotate(
            rf"$q_*({a})$",
            (a + 0.38, value),
            fontsize=8,
            va="center",
        )
    ax.axhline(0.0, color="0.5", linestyle="--", linewidth=0.8)
    ax.set_xticks(actions)
    ax.set_xlim(0.4, k + 0.9)
    ax.set_xlabel("Action")
    ax.set_ylabel("Reward distribution")
    ax.set_title(f"Figure 2.1: one problem of the {k}-armed testbed")
    return FigureResult(fig, {"q_star": q_star, "samples": drawn})


def epsilon_greedy(*, rng: RNGLike = None, runs: int = 2000, steps: int = 1000) -> FigureResult:
    """Figure 2.2: epsilon-greedy action-value methods (sample averages) on the testbed.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each epsilon gets its own child stream.
    runs : int
        Independent problems of the testbed averaged over (2000 in the book).
    steps : int
        Steps of each run (1000 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``epsilon`` (3,), and ``average_reward`` and ``percent_optimal`` (3,
        steps), the mean curves of epsilon = 0 (greedy), 0.01 and 0.1.
    """
    problem = bandits.make("testbed")
    results = [
        bandits.epsilon_greedy(problem, steps=steps, epsilon=eps, runs=runs, rng=child)
        for eps, child in zip(FIGURE_2_2_EPSILONS, children(rng, 3), strict=True)
    ]
    labels = [
        rf"$\varepsilon = {eps:g}$" + (" (greedy)" if eps == 0 else "")
        for eps in FIGURE_2_2_EPSILONS
    ]
    fig, top, bottom = _two_panels()
    data = _draw_runs(results, labels, reward=top, optimal=bottom)
    fig.suptitle(f"Figure 2.2: ε-greedy action-value methods, 10-armed testbed ({runs} runs)")
    return FigureResult(fig, {"epsilon": np.array(FIGURE_2_2_EPSILONS), **data})


def optimistic(*, rng: RNGLike = None, runs: int = 2000, steps: int = 1000) -> FigureResult:
    """Figure 2.3: optimistic initial values (Q1 = 5, greedy) against epsilon-greedy.

    Both methods use a constant step size alpha = 0.1; the realistic one starts from
    Q1 = 0 and explores with epsilon = 0.1.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each method gets its own child stream.
    runs : int
        Independent problems of the testbed averaged over (2000 in the book).
    steps : int
        Steps of each run (1000 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``percent_optimal`` (2, steps), optimistic greedy first then realistic
        epsilon-greedy, and their ``average_reward`` (2, steps) (not drawn).
    """
    problem = bandits.make("testbed")
    first, second = children(rng, 2)
    results = [
        bandits.epsilon_greedy(
            problem, steps=steps, epsilon=0.0, alpha=0.1, initial=5.0, runs=runs, rng=first
        ),
        bandits.epsilon_greedy(
            problem, steps=steps, epsilon=0.1, alpha=0.1, initial=0.0, runs=runs, rng=second
        ),
    ]
    labels = [
        r"optimistic, greedy: $Q_1 = 5$, $\varepsilon = 0$",
        r"realistic, $\varepsilon$-greedy: $Q_1 = 0$, $\varepsilon = 0.1$",
    ]
    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    ax = fig.subplots()
    data = _draw_runs(results, labels, reward=None, optimal=ax)
    ax.set_ylim(0, 100)
    ax.set_xlabel("Steps")
    ax.set_ylabel("% Optimal action")
    ax.set_title(rf"Figure 2.3: optimistic initial action values ($\alpha = 0.1$, {runs} runs)")
    return FigureResult(fig, data)


def ucb(*, rng: RNGLike = None, runs: int = 2000, steps: int = 1000) -> FigureResult:
    """Figure 2.4: upper-confidence-bound selection (c = 2) against epsilon-greedy (0.1).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each method gets its own child stream.
    runs : int
        Independent problems of the testbed averaged over (2000 in the book).
    steps : int
        Steps of each run (1000 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``average_reward`` (2, steps), UCB first then epsilon-greedy, and their
        ``percent_optimal`` (2, steps) (not drawn).
    """
    problem = bandits.make("testbed")
    first, second = children(rng, 2)
    results = [
        bandits.ucb(problem, steps=steps, c=2.0, runs=runs, rng=first),
        bandits.epsilon_greedy(problem, steps=steps, epsilon=0.1, runs=runs, rng=second),
    ]
    labels = [r"UCB, $c = 2$", r"$\varepsilon$-greedy, $\varepsilon = 0.1$"]
    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    ax = fig.subplots()
    data = _draw_runs(results, labels, reward=ax, optimal=None)
    ax.legend(frameon=False, loc="lower right")
    ax.set_xlabel("Steps")
    ax.set_ylabel("Average reward")
    ax.set_title(f"Figure 2.4: upper-confidence-bound action selection ({runs} runs)")
    return FigureResult(fig, data)


def gradient(*, rng: RNGLike = None, runs: int = 2000, steps: int = 1000) -> FigureResult:
    """Figure 2.5: the gradient bandit with and without a reward baseline (q* mean +4).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each curve gets its own child stream.
    runs : int
        Independent problems of the testbed averaged over (2000 in the book).
    steps : int
        Steps of each run (1000 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``alpha`` (4,) and ``baseline`` (4,) bool, the settings of each curve
        (with baseline at alpha 0.1 and 0.4, then without), and ``percent_optimal`` (4,
        steps) with ``average_reward`` (4, steps) (not drawn).
    """
    problem = bandits.testbed(mean=4.0)
    settings = [(base, alpha) for base in (True, False) for alpha in FIGURE_2_5_ALPHAS]
    results = [
        bandits.gradient_bandit(
            problem, steps=steps, alpha=alpha, baseline=base, runs=runs, rng=child
        )
        for (base, alpha), child in zip(settings, children(rng, len(settings)), strict=True)
    ]
    labels = [
        rf"$\alpha = {alpha:g}$, " + ("with baseline" if base else "without baseline")
        for base, alpha in settings
    ]
    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    ax = fig.subplots()
    data = _draw_runs(results, labels, reward=None, optimal=ax)
    for line in ax.get_lines()[len(FIGURE_2_5_ALPHAS) :]:
        line.set_linestyle("--")
    ax.legend(frameon=False)
    ax.set_ylim(0, 100)
    ax.set_xlabel("Steps")
    ax.set_ylabel("% Optimal action")
    ax.set_title(rf"Figure 2.5: gradient bandit, $q_*(a) \sim N(4, 1)$ ({runs} runs)")
    data["alpha"] = np.array([alpha for _, alpha in settings])
    data["baseline"] = np.array([base for base, _ in settings])
    return FigureResult(fig, data)


def _study_method(name: str) -> tuple[Callable[..., bandits.BanditResult], dict[str, Any]]:
    """Figure 2.6's method ``name``: the function swept and its arguments that stay fixed."""
    if name == "optimistic":  # greedy (epsilon = 0) with a constant step size, over Q_1
        return bandits.epsilon_greedy, {"epsilon": 0.0, "alpha": 0.1}
    methods: dict[str, Callable[..., bandits.BanditResult]] = {
        "epsilon_greedy": bandits.epsilon_greedy,
        "gradient_bandit": bandits.gradient_bandit,
        "ucb": bandits.ucb,
    }
    return methods[name], {}


def _fraction(x: float) -> str:
    """A power of two as the book labels it: 1/128, 1/4, 1, 2."""
    return str(Fraction(x).limit_denominator(1024))


def parameter_study(*, rng: RNGLike = None, runs: int = 2000, steps: int = 1000) -> FigureResult:
    """Figure 2.6: average reward over the first ``steps`` steps against each parameter.

    Four methods on the 10-armed testbed, each over a grid of powers of two:
    epsilon-greedy (epsilon 1/128 .. 1/4), the gradient bandit (alpha 1/32 .. 2), UCB
    (c 1/16 .. 4) and greedy with optimistic initialisation Q0 (1/4 .. 4, alpha = 0.1).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each method's sweep gets its own child stream.
    runs : int
        Independent problems of the testbed at each point (2000 in the book).
    steps : int
        Steps of each run, whose rewards are averaged (1000 in the book).

    Returns
    -------
    FigureResult
        ``data``: for each method (``epsilon_greedy``, ``gradient_bandit``, ``ucb``,
        ``optimistic``) the mean reward at each grid point, and ``<method>_grid``, the
        parameter values.
    """
    labels = {
        "epsilon_greedy": r"$\varepsilon$-greedy ($\varepsilon$)",
        "gradient_bandit": r"gradient bandit ($\alpha$)",
        "ucb": r"UCB ($c$)",
        "optimistic": r"greedy with optimistic initialisation ($Q_0$, $\alpha = 0.1$)",
    }
    problem = bandits.make("testbed")
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    ax = fig.subplots()
    data: dict[str, np.ndarray] = {}
    streams = children(rng, len(FIGURE_2_6_GRIDS))
    for (name, parameter, lo, hi), stream in zip(FIGURE_2_6_GRIDS, streams, strict=True):
        grid = 2.0 ** np.arange(lo, hi + 1)
        method, fixed = _study_method(name)
        # One lockstep call per method, all its settings side by side along the runs axis
        # (chunk: by default a sweep of 2000 runs a setting plays each setting alone).
        study = experiment.sweep(
            method,
            problem,
            grid={parameter: grid.tolist()},
            runs=runs,
            rng=stream,
            chunk=grid.size,
            fields=["rewards"],
            steps=steps,
            **fixed,
        )
        per_run = study["rewards"].mean(axis=-1).T  # each run's average reward, (runs, grid)
        plot.learning_curve(per_run, grid, ax=ax, label=labels[name])
        data[name] = per_run.mean(axis=0)
        data[f"{name}_grid"] = grid
    ax.set_xscale("log", base=2)
    ticks = 2.0 ** np.arange(-7, 3)
    ax.set_xticks(ticks, [_fraction(x) for x in ticks])
    ax.minorticks_off()
    ax.set_xlabel(r"parameter: $\varepsilon$, $\alpha$, $c$ or $Q_0$ (log scale)")
    ax.set_ylabel(f"Average reward\nover first {steps} steps")
    fig.legend(frameon=False, loc="outside lower center", ncols=2)
    ax.set_title(f"Figure 2.6: a parameter study of the bandit algorithms ({runs} runs)")
    return FigureResult(fig, data)


def softmax(*, rng: RNGLike = None, runs: int = 2000, steps: int = 1000) -> FigureResult:
    """Softmax (Gibbs) action selection with sample averages at several temperatures.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each temperature gets its own child stream.
    runs : int
        Independent problems of the testbed averaged over.
    steps : int
        Steps of each run.

    Returns
    -------
    FigureResult
        ``data``: ``tau`` (4,), and ``average_reward`` and ``percent_optimal`` (4, steps),
        the mean curves at tau = 0.01, 0.1, 0.3 and 1.
    """
    problem = bandits.make("testbed")
    results = [
        bandits.softmax(problem, steps=steps, tau=tau, runs=runs, rng=child)
        for tau, child in zip(SOFTMAX_TAUS, children(rng, len(SOFTMAX_TAUS)), strict=True)
    ]
    labels = [rf"$\tau = {tau:g}$" for tau in SOFTMAX_TAUS]
    fig, top, bottom = _two_panels()
    data = _draw_runs(results, labels, reward=top, optimal=bottom)
    fig.suptitle(f"Softmax action selection at four temperatures, 10-armed testbed ({runs} runs)")
    return FigureResult(fig, {"tau": np.array(SOFTMAX_TAUS), **data})


def nonstationary(*, rng: RNGLike = None, runs: int = 2000, steps: int = 10_000) -> FigureResult:
    """Exercise 2.5: sample averages against a constant step size on a drifting testbed.

    All q*(a) start equal and take independent random walks; both methods are
    epsilon-greedy with epsilon = 0.1. At step 1 every action is optimal (all q*(a) are
    equal), so both % optimal curves start at 100.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each method gets its own child stream.
    runs : int
        Independent problems averaged over.
    steps : int
        Steps of each run (10,000 in the exercise).

    Returns
    -------
    FigureResult
        ``data``: ``average_reward`` and ``percent_optimal`` (2, steps), sample averages
        first, then the constant step size alpha = 0.1.
    """
    problem = bandits.make("testbed-nonstationary")
    first, second = children(rng, 2)
    results = [
        bandits.epsilon_greedy(problem, steps=steps, epsilon=0.1, runs=runs, rng=first),
        bandits.epsilon_greedy(problem, steps=steps, epsilon=0.1, alpha=0.1, runs=runs, rng=second),
    ]
    labels = [r"sample averages, $\alpha = 1/n$", r"constant step size, $\alpha = 0.1$"]
    fig, top, bottom = _two_panels()
    data = _draw_runs(results, labels, reward=top, optimal=bottom)
    fig.suptitle(rf"Exercise 2.5: a nonstationary testbed, $\varepsilon = 0.1$ ({runs} runs)")
    return FigureResult(fig, data)


def binary(*, rng: RNGLike = None, runs: int = 2000, steps: int = 500) -> FigureResult:
    """1st edition, Figures 2.3 and 2.4: binary bandit tasks A and B.

    Four methods on each task: the learning automata L_R-I (alpha = 0.1) and L_R-P
    (alpha = beta = 0.1), the supervised method, and an epsilon-greedy action-value
    method (epsilon = 0.1, sample averages).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each curve gets its own child stream.
    runs : int
        Independent runs of each method on each task.
    steps : int
        Steps of each run (500 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``methods`` (4,), the method names, and ``percent_optimal`` (2, 4,
        steps): task A then B, the methods in that order.
    """
    methods = {
        r"$L_{R-I}$, $\alpha = 0.1$": lambda p, **run: bandits.learning_automaton(
            p, alpha=0.1, beta=0.0, **run
        ),
        r"$L_{R-P}$, $\alpha = \beta = 0.1$": lambda p, **run: bandits.learning_automaton(
            p, alpha=0.1, beta=0.1, **run
        ),
        "supervised": lambda p, **run: bandits.supervised(p, **run),
        r"action values, $\varepsilon = 0.1$": lambda p, **run: bandits.epsilon_greedy(
            p, epsilon=0.1, **run
        ),
    }
    streams = iter(children(rng, len(BINARY_TASKS) * len(methods)))
    fig = Figure(figsize=(11, 4.5), layout="constrained")
    axes = fig.subplots(1, len(BINARY_TASKS), sharey=True)
    percent = []
    for ax, (name, p) in zip(axes, BINARY_TASKS, strict=True):
        problem = bandits.make(name)
        results = [
            method(problem, steps=steps, runs=runs, rng=next(streams))
            for method in methods.values()
        ]
        percent.append(
            _draw_runs(results, list(methods), reward=None, optimal=ax)["percent_optimal"]
        )
        ax.set_ylim(0, 100)
        ax.set_xlabel("Steps")
        ax.set_title(f"task {name[-1].upper()}: success probabilities {p[0]:g} and {p[1]:g}")
    axes[0].set_ylabel("% Optimal action")
    fig.suptitle(f"1st edition, Figures 2.3 and 2.4: binary bandit tasks ({runs} runs)")
    names = np.array(["L_R-I", "L_R-P", "supervised", "epsilon-greedy"])
    return FigureResult(fig, {"methods": names, "percent_optimal": np.stack(percent)})


FIGURES = (
    FigureSpec(
        "bandits-testbed",
        "The 10-armed testbed: reward distributions of one problem",
        "Figure 2.1, section 2.3",
        reward_distributions,
        full={"samples": 2000},
        quick={"samples": 500},
        book=BookSize(
            {"samples": None},
            "The book draws the distributions themselves; here, violins of sampled rewards.",
        ),
    ),
    FigureSpec(
        "bandits-epsilon-greedy",
        "Epsilon-greedy action-value methods on the 10-armed testbed",
        "Figure 2.2, section 2.3",
        epsilon_greedy,
        full={"runs": 2000, "steps": 1000},
        quick={"runs": 500, "steps": 1000},
        book=TESTBED,
    ),
    FigureSpec(
        "bandits-optimistic",
        "Optimistic initial values against epsilon-greedy",
        "Figure 2.3, section 2.6",
        optimistic,
        full={"runs": 2000, "steps": 1000},
        quick={"runs": 1000, "steps": 1000},
        book=TESTBED,
    ),
    FigureSpec(
        "bandits-ucb",
        "Upper-confidence-bound action selection against epsilon-greedy",
        "Figure 2.4, section 2.7",
        ucb,
        full={"runs": 2000, "steps": 1000},
        quick={"runs": 2000, "steps": 1000},
        book=TESTBED,
    ),
    FigureSpec(
        "bandits-gradient",
        "The gradient bandit with and without a reward baseline",
        "Figure 2.5, section 2.8",
        gradient,
        full={"runs": 2000, "steps": 1000},
        quick={"runs": 300, "steps": 1000},
        book=TESTBED,
    ),
    FigureSpec(
        "bandits-parameter-study",
        "A parameter study of the bandit algorithms",
        "Figure 2.6, section 2.10",
        parameter_study,
        full={"runs": 2000, "steps": 1000},
        quick={"runs": 2000, "steps": 1000},  # fewer runs blur its few-hundredths claims
        book=TESTBED,
    ),
    FigureSpec(
        "bandits-softmax",
        "Softmax action selection at four temperatures",
        "Exercise 2.2, section 2.3 (1st edition)",
        softmax,
        full={"runs": 2000, "steps": 1000},
        quick={"runs": 500, "steps": 1000},
        book=BookSize(
            {"runs": None, "steps": None},
            "The exercise asks for this experiment; the book has no figure of it.",
        ),
    ),
    FigureSpec(
        "bandits-nonstationary",
        "Sample averages against a constant step size on a nonstationary testbed",
        "Exercise 2.5, section 2.5",
        nonstationary,
        full={"runs": 2000, "steps": 10_000},
        quick={"runs": 300, "steps": 5000},
        book=BookSize(
            {"runs": None, "steps": 10_000},
            "The exercise asks for this experiment; the book has no figure of it.",
        ),
    ),
    FigureSpec(
        "bandits-binary",
        "Binary bandit tasks: learning automata, the supervised method, action values",
        "Figures 2.3 and 2.4, section 2.4 (1st edition)",
        binary,
        full={"runs": 2000, "steps": 500},
        quick={"runs": 500, "steps": 500},
        book=BookSize({"runs": None, "steps": 500}),
    ),
)
