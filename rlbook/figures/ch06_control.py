"""Control figures of chapters 6 and 12: Sarsa, Q-learning, Expected Sarsa, Double Q, traces.

Each function calls the public API (``rl.envs``, ``rl.td``, ``rl.plot``) and returns the
Figure with the numbers it drew. Every method of a figure gets its own child generator
(``Generator.spawn``), so the curves are independent and the whole figure is reproducible
from the one seed its spec declares; curves are means over runs with a 95% confidence band.

Greedy paths: after learning, each run's greedy policy (argmax of its Q, the first action
among ties) is followed from the start state on the deterministic grid; a path that has not
reached the goal after S steps loops, and counts as length -1. A panel draws the most
common path (the mode over runs) and says how many runs take it; ``data`` holds every run's
path length.

Example 12.1 replays one episode: while every action value is 0 the epsilon-greedy policy is
uniformly random (ties are broken at random), and the three methods draw their random numbers
in the same order, so with one seed one-step Sarsa, n-step Sarsa and Sarsa(lambda) walk the
same path; the figure records it through a thin wrapper of the simulator protocol
(:class:`_Recorder`) and checks that the three paths agree.

Examples
--------
>>> from rlbook.figures import ch06_control as chapter6
>>> result = chapter6.maximization_bias(rng=0, runs=50, episodes=30)
>>> result.data["percent_left"].shape
(2, 30)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from rlbook import envs, experiment, plot, td
from rlbook._validation import RNGLike
from rlbook.figures import BookSize, FigureResult, FigureSpec
from rlbook.figures._seeds import children
from rlbook.mdp import FiniteMDP
from rlbook.results import ControlResult

if TYPE_CHECKING:
    from matplotlib.typing import LineStyleType

#: Exploration rate and step size of Examples 6.5 and 6.6 and of Figure 6.3.
EPSILON = 0.1
ALPHA = 0.5

#: The step sizes of Figure 6.3.
FIGURE_6_3_ALPHAS = tuple(np.round(np.arange(0.1, 1.0001, 0.1), 1))

#: The methods of Figure 6.3, in the order drawn: (label, function).
FIGURE_6_3_METHODS = (
    ("Sarsa", td.sarsa),
    ("Expected Sarsa", td.expected_sarsa),
    ("Q-learning", td.q_learning),
)

#: Example 6.7: epsilon, alpha, and the optimal % of left actions from A (epsilon / 2).
FIGURE_6_5_EPSILON = 0.1
FIGURE_6_5_ALPHA = 0.1
FIGURE_6_5_OPTIMAL = 100 * FIGURE_6_5_EPSILON / 2

#: The grid world of Example 12.1 (reward +1 on reaching G, 0 otherwise).
TRACES_MAP = (
    "..........",
    "..........",
    ".S........",
    "......G...",
    "..........",
    "..........",
)


def _cells(mdp: FiniteMDP) -> np.ndarray:
    """The (row, col) cell of every state of a grid world, shape (S, 2)."""
    if mdp.grid_cells is None:
        raise ValueError(f"{mdp.name} is not a grid world: it has no cells to draw")
    return mdp.grid_cells


# ---------------------------------------------------------------------- greedy paths
def _greedy_paths(mdp: FiniteMDP, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Follow each run's greedy policy from the start on a deterministic grid, all runs at once.

    Returns ``(states, lengths)``: ``states`` (runs, S + 1), the states visited, padded with
    -1, and ``lengths`` (runs,), the steps to the goal, -1 for a path that loops.
    """
    runs = Q.shape[0]
    q = np.where(mdp.allowed, Q, -np.inf)
    rng = np.random.default_rng(0)  # the grids are deterministic: nothing is drawn from it
    s = np.asarray(mdp.reset(rng, size=runs))
    states = np.full((runs, mdp.n_states + 1), -1)
    states[:, 0] = s
    lengths = np.full(runs, -1)
    alive = np.ones(runs, dtype=bool)
    for t in range(mdp.n_states):
        go = np.flatnonzero(alive)
        a = q[go, s[go]].argmax(axis=1)
        s_next, _, terminated = mdp.step(s[go], a, rng)
        s[go] = s_next
        states[go, t + 1] = s_next
        lengths[go[terminated]] = t + 1
        alive[go[terminated]] = False
        if not alive.any():
            break
    states[lengths < 0] = -1  # a loop is no path
    return states, lengths


def _common_path(mdp: FiniteMDP, states: np.ndarray) -> tuple[np.ndarray, int]:
    """The path most runs share, as (row, col) cells (L, 2), and how many runs take it.

    An empty path (and 0) if every run loops.
    """
    paths, counts = np.unique(states, axis=0, return_counts=True)
    reached = paths[:, 0] >= 0
    if not reached.any():
        return np.zeros((0, 2), dtype=int), 0
    best = counts[reached].argmax()
    path = paths[reached][best]
    return _cells(mdp)[path[path >= 0]], int(counts[reached][best])


def _path_label(label: str, cells: np.ndarray, count: int, runs: int) -> str:
    """A legend entry: the method, the drawn path's steps, and how many runs share it."""
    return f"{label}: {len(cells) - 1} steps ({count} of {runs} runs)"


def _draw_path(ax: Axes, cells: np.ndarray, *, color: str, label: str) -> None:
    """A path of (row, col) cells as a line through the cell centres, a dot on each cell."""
    if len(cells):
        ax.plot(
            cells[:, 1],
            cells[:, 0],
            color=color,
            linewidth=2.2,
            label=label,
            marker="o",
            markersize=4.5,
            solid_capstyle="round",
            solid_joinstyle="round",
        )


def _mark(ax: Axes, cells: dict[str, tuple[int, int]]) -> None:
    """Letters (S, G, ...) in grid cells, on top of any path."""
    box = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "0.4"}
    for text, (r, c) in cells.items():
        ax.text(
            c, r, text, ha="center", va="center", fontsize=11, fontweight="bold", bbox=box, zorder=5
        )


def _blank_grid(ax: Axes, mdp: FiniteMDP, title: str | None = None) -> None:
    """The grid lines of a grid world, every cell white (cliff cells grey)."""
    plot.value_grid(mdp, np.zeros(mdp.n_states), ax=ax, annotate=False, cmap="Greys", title=title)
    ax.set_facecolor("0.75")  # cells with no state (the cliff) show the background


# ---------------------------------------------------------------------- Example 6.5
def windy_gridworld(*, rng: RNGLike = None, runs: int = 100, episodes: int = 170) -> FigureResult:
    """Example 6.5: Sarsa on the windy gridworld, with king's moves (Exercise 6.9) beside it.

    Sarsa with epsilon = 0.1, alpha = 0.5 and initial values 0, the book's settings. Left:
    episodes completed against time steps, as in the book, but averaged over ``runs`` runs
    (the book shows one run): the line is the mean over runs of the time step at which each
    episode ended, the band its 95% confidence interval. Right: the most common greedy path
    after learning, on the grid with the wind of each column. After 170 episodes the
    episodes are short (about 22 steps, 15 at best), but the greedy policy is optimal in only
    some of the runs: the estimates of actions that only exploration tries are stale, and in
    some runs a bump into the edge looks best, so that the greedy path loops.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; the four-move and the king's-move runs get child streams.
    runs : int
        Independent runs of each setting (the book shows one).
    episodes : int
        Episodes per run (170 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``cumulative_steps`` and ``lengths`` (2, episodes), the mean over runs of
        the time step at which each episode ended and of its length; ``path_lengths`` (2,
        runs), each run's greedy path length (-1: it loops); ``path`` and ``king_path``, the
        drawn paths as (row, col) cells. Four moves first, then king's moves.
    """
    worlds = (envs.make("windy-gridworld"), envs.make("windy-gridworld", king_moves=True))
    labels = ("four moves", "king's moves (Exercise 6.9)")
    results = [
        td.sarsa(mdp, episodes=episodes, alpha=ALPHA, epsilon=EPSILON, runs=runs, rng=child)
        for mdp, child in zip(worlds, children(rng, 2), strict=True)
    ]
    fig = Figure(figsize=(12, 4.6), layout="constrained")
    curve_ax, grid_ax = fig.subplots(1, 2, width_ratios=(1, 1.15))
    episode = np.arange(1, episodes + 1)
    cumulative, lengths, path_lengths, paths = [], [], [], []
    for mdp, result, label, color in zip(worlds, results, labels, ("C0", "C1"), strict=True):
        steps = np.cumsum(result.lengths, axis=1)
        mean, low, high = plot.mean_and_band(steps)
        curve_ax.plot(mean, episode, color=color, label=f"Sarsa, {label}")
        curve_ax.fill_betweenx(episode, low, high, color=color, alpha=0.25, linewidth=0)
        states, n = _greedy_paths(mdp, result.Q)
        cumulative.append(mean)
        lengths.append(result.lengths.mean(axis=0))
        path_lengths.append(n)
        paths.append(_common_path(mdp, states))
    curve_ax.set_xlabel("Time steps")
    curve_ax.set_ylabel("Episodes")
    curve_ax.set_xlim(0, None)
    curve_ax.set_ylim(0, episodes)
    curve_ax.legend(loc="lower right", frameon=False)
    curve_ax.set_title(f"Episodes completed (mean of {runs} runs, 95% band)")
    mdp = worlds[0]
    _blank_grid(grid_ax, mdp)
    for (cells, count), label, color in zip(paths, labels, ("C0", "C1"), strict=True):
        _draw_path(grid_ax, cells, color=color, label=_path_label(label, cells, count, runs))
    _mark(grid_ax, {"S": (3, 0), "G": (3, 7)})
    wind = envs.grid.WINDY_WIND
    grid_ax.set_xticks(range(len(wind)), [str(w) for w in wind])
    grid_ax.tick_params(labelbottom=True)
    grid_ax.set_xlabel("wind strength (upward) of each column")
    grid_ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1, frameon=False)
    grid_ax.set_title(f"Greedy paths after {episodes} episodes (the most common)")
    fig.suptitle(
        rf"Example 6.5: Sarsa on the windy gridworld ($\varepsilon$ = {EPSILON}, "
        rf"$\alpha$ = {ALPHA})"
    )
    data = {
        "cumulative_steps": np.stack(cumulative),
        "lengths": np.stack(lengths),
        "path_lengths": np.stack(path_lengths),
        "path": paths[0][0],
        "king_path": paths[1][0],
    }
    return FigureResult(fig, data)


# ---------------------------------------------------------------------- Example 6.6
def cliff_walking(*, rng: RNGLike = None, runs: int = 1000, episodes: int = 500) -> FigureResult:
    """Example 6.6: Sarsa against Q-learning on cliff walking, online returns and greedy paths.

    Both methods with epsilon = 0.1 and alpha = 0.5. Top: the sum of rewards during each
    episode, the mean over ``runs`` runs with its 95% band (the book averages and smooths;
    here the many runs do the smoothing). Bottom: the greedy paths after learning: Q-learning
    learns the optimal path along the edge of the cliff, but its epsilon-greedy behaviour
    falls off now and then, so its online return is worse than that of Sarsa, which learns
    the longer, safer path.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each method gets its own child stream.
    runs : int
        Independent runs of each method.
    episodes : int
        Episodes per run (500 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``returns`` (2, episodes), the mean sum of rewards of each episode;
        ``path_lengths`` (2, runs), each run's greedy path length (-1: it loops); and the
        drawn ``sarsa_path`` and ``q_path`` as (row, col) cells. Sarsa first.
    """
    mdp = envs.make("cliff-walking")
    methods = (("Sarsa", td.sarsa, "C0"), ("Q-learning", td.q_learning, "C3"))
    fig = Figure(figsize=(8, 7.5), layout="constrained")
    curve_ax, grid_ax = fig.subplots(2, 1, height_ratios=(1.6, 1))
    returns, path_lengths, paths = [], [], []
    for (label, method, color), child in zip(methods, children(rng, 2), strict=True):
        result = method(mdp, episodes=episodes, alpha=ALPHA, epsilon=EPSILON, runs=runs, rng=child)
        plot.learning_curve(result.returns, ax=curve_ax, label=label, color=color)
        states, n = _greedy_paths(mdp, result.Q)
        returns.append(result.returns.mean(axis=0))
        path_lengths.append(n)
        paths.append(_common_path(mdp, states))
    curve_ax.set_ylim(-100, 0)
    curve_ax.set_xlim(0, episodes)
    curve_ax.set_xlabel("Episodes")
    curve_ax.set_ylabel("Sum of rewards\nduring episode")
    curve_ax.legend(loc="lower right", frameon=False)
    curve_ax.set_title(f"Online performance (mean of {runs} runs, 95% band)")
    _blank_grid(grid_ax, mdp)
    for (cells, count), (label, _, color), offset in zip(
        paths, methods, (-0.08, 0.08), strict=True
    ):
        shifted = cells + np.array([offset, 0.0])  # keep overlapping stretches apart
        _draw_path(grid_ax, shifted, color=color, label=_path_label(label, cells, count, runs))
    _mark(grid_ax, {"S": (3, 0), "G": (3, 11)})
    grid_ax.text(5.5, 3, "The Cliff", ha="center", va="center", fontsize=12)
    grid_ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=2, frameon=False)
    grid_ax.set_title(f"Greedy paths after {episodes} episodes (the most common)")
    fig.suptitle(
        rf"Example 6.6: cliff walking ($\varepsilon$ = {EPSILON}, "
        rf"$\alpha$ = {ALPHA})"
    )
    data = {
        "returns": np.stack(returns),
        "path_lengths": np.stack(path_lengths),
        "sarsa_path": paths[0][0],
        "q_path": paths[1][0],
    }
    return FigureResult(fig, data)


# ---------------------------------------------------------------------- Figure 6.3
def _alpha_study(
    method: Callable[..., ControlResult],
    mdp: FiniteMDP,
    alphas: tuple[float, ...],
    runs: int,
    episodes: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """The sum of rewards of every episode of every run at each alpha, (alphas, runs, episodes).

    One sweep over alpha (epsilon = 0.1): ``rl.experiment`` packs cells along the runs axis,
    as many to a lockstep call as make about 2000 runs (a cell with more runs plays alone).
    """
    study = experiment.sweep(
        method,
        mdp,
        grid={"alpha": alphas},
        runs=runs,
        rng=rng,
        fields=["returns"],
        episodes=episodes,
        epsilon=EPSILON,
    )
    returns: np.ndarray = study["returns"]
    return returns


def interim_asymptotic(
    *,
    rng: RNGLike = None,
    interim_runs: int = 5000,
    interim_episodes: int = 100,
    asymptotic_runs: int = 10,
    asymptotic_episodes: int = 3000,
    alphas: tuple[float, ...] = FIGURE_6_3_ALPHAS,
) -> FigureResult:
    """Figure 6.3: interim and asymptotic performance of TD control on cliff walking vs alpha.

    Sarsa, Expected Sarsa and Q-learning, epsilon = 0.1. Interim performance is the mean
    sum of rewards per episode over the first ``interim_episodes`` episodes (100 in the
    book, averaged over 50,000 runs); asymptotic performance is the book's mean over 100,000
    episodes (10 runs), which that many episodes make a steady-state average. Here it is
    estimated by the mean over the second half of ``asymptotic_episodes`` episodes of each
    run, the first half discarded as the learning transient (its weight in the book's
    average is under 1%). Where a method keeps getting worse (Sarsa at large alpha), the
    number depends on the horizon, as the book's does.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each of the six sweeps (a method's interim or asymptotic study)
        gets a child stream, and each lockstep call of a sweep a stream of its own.
    interim_runs : int
        Runs averaged over for the interim performance.
    interim_episodes : int
        Episodes of the interim average (100 in the book).
    asymptotic_runs : int
        Runs averaged over for the asymptotic performance (10 in the book).
    asymptotic_episodes : int
        Episodes per asymptotic run, the second half of which is averaged.
    alphas : tuple of float
        The step sizes, in (0, 1].

    Returns
    -------
    FigureResult
        ``data``: ``alphas`` (n,), ``methods`` (3,), and ``interim`` and ``asymptotic`` (3,
        n), the mean sum of rewards per episode of each method at each alpha.
    """
    mdp = envs.make("cliff-walking")
    streams = iter(children(rng, 2 * len(FIGURE_6_3_METHODS)))
    burn_in = asymptotic_episodes // 2
    fig = Figure(figsize=(10, 5.5), layout="constrained")
    ax = fig.subplots()
    interim, asymptotic = [], []
    styles = {"Sarsa": ("C0", "v"), "Expected Sarsa": ("C3", "x"), "Q-learning": ("k", "s")}
    for label, method in FIGURE_6_3_METHODS:
        short = _alpha_study(method, mdp, alphas, interim_runs, interim_episodes, next(streams))
        long = _alpha_study(
            method, mdp, alphas, asymptotic_runs, asymptotic_episodes, next(streams)
        )
        early = short.mean(axis=-1).T  # each run's mean return, (runs, alphas)
        late = long[..., burn_in:].mean(axis=-1).T
        color, marker = styles[label]
        curves: tuple[tuple[np.ndarray, str, LineStyleType], ...] = (
            (late, "Asymptotic", "-"),
            (early, "Interim", "--"),
        )
        for values, kind, line in curves:
            mean, _ = plot.learning_curve(
                values, alphas, ax=ax, label=f"{kind} {label}", color=color
            )
            mean.set_linestyle(line)
            mean.set_marker(marker)
        interim.append(early.mean(axis=0))
        asymptotic.append(late.mean(axis=0))
    bottom = -160
    ax.set_ylim(bottom, 0)
    below = [  # points off the book's y range, named at the bottom edge
        f"{kind} {label}, $\\alpha$ = {alpha:g}: {value:.0f}"
        for kind, values in (("asymptotic", asymptotic), ("interim", interim))
        for (label, _), row in zip(FIGURE_6_3_METHODS, values, strict=True)
        for alpha, value in zip(alphas, row, strict=True)
        if value < bottom
    ]
    if below:
        more = f"\n... and {len(below) - 3} more" if len(below) > 3 else ""
        note = "Below the axes:\n" + "\n".join(below[:3]) + more
        # at the bottom centre, where the curves of the book's figure leave room
        ax.text(0.5, 0.03, note, transform=ax.transAxes, fontsize=8, color="0.3", ha="center")
    ax.set_xlim(min(alphas) - 0.02, max(alphas) + 0.02)
    ax.set_xticks(alphas)
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel("Sum of rewards\nper episode")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    ax.set_title(
        f"Figure 6.3: TD control on cliff walking ($\\varepsilon$ = {EPSILON}); interim: first "
        f"{interim_episodes:,} episodes, {interim_runs:,} runs;\nasymptotic: episodes "
        f"{burn_in + 1:,}-{asymptotic_episodes:,} of {asymptotic_runs:,} runs (95% bands)",
        fontsize=10,
    )
    data = {
        "alphas": np.array(alphas, dtype=float),
        "methods": np.array([label for label, _ in FIGURE_6_3_METHODS]),
        "interim": np.stack(interim),
        "asymptotic": np.stack(asymptotic),
    }
    return FigureResult(fig, data)


# ---------------------------------------------------------------------- Figure 6.5
def maximization_bias(
    *, rng: RNGLike = None, runs: int = 10_000, episodes: int = 300
) -> FigureResult:
    """Figure 6.5: Q-learning against Double Q-learning on the maximization-bias MDP.

    Both with epsilon = 0.1 and alpha = 0.1 (Example 6.7). An episode that goes left from A
    passes through B and has two steps; one that goes right ends at once, in one step: the
    action taken in A is read from the episode lengths of the results. The optimal policy
    goes right, so the epsilon-greedy one goes left 5% of the time (the dotted line).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator; each method gets its own child stream.
    runs : int
        Independent runs of each method (10,000 in the book).
    episodes : int
        Episodes per run (300 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``percent_left`` (2, episodes), the % of runs that went left from A in
        each episode, Q-learning first, then Double Q-learning.
    """
    mdp = envs.make("maximization-bias")
    methods = (
        ("Q-learning", td.q_learning, "C3"),
        ("Double Q-learning", td.double_q_learning, "C2"),
    )
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    percent = []
    for (label, method, color), child in zip(methods, children(rng, 2), strict=True):
        result = method(
            mdp,
            episodes=episodes,
            alpha=FIGURE_6_5_ALPHA,
            epsilon=FIGURE_6_5_EPSILON,
            runs=runs,
            rng=child,
        )
        left = 100.0 * (result.lengths == 2)  # left from A: A -> B -> end, two steps
        plot.learning_curve(left, ax=ax, label=label, color=color)
        percent.append(left.mean(axis=0))
    ax.axhline(FIGURE_6_5_OPTIMAL, color="k", linestyle=":", linewidth=1.2, label="optimal")
    ax.set_xlim(1, episodes)
    ax.set_ylim(0, 100)
    ticks = [FIGURE_6_5_OPTIMAL, 25, 50, 75, 100]
    ax.set_yticks(ticks, [f"{t:g}%" for t in ticks])
    ax.set_xlabel("Episodes")
    ax.set_ylabel("% left actions\nfrom A")
    ax.legend(frameon=False)
    ax.set_title(
        rf"Figure 6.5: maximization bias ($\varepsilon$ = {FIGURE_6_5_EPSILON}, "
        rf"$\alpha$ = {FIGURE_6_5_ALPHA}, {runs} runs, 95% bands)"
    )
    return FigureResult(fig, {"percent_left": np.stack(percent)})


# ---------------------------------------------------------------------- Example 12.1
class _Recorder:
    """A grid world behind the batched simulator protocol that logs every (S, A) stepped."""

    def __init__(self, mdp: FiniteMDP):
        self.mdp = mdp
        self.n_states, self.n_actions = mdp.n_states, mdp.n_actions
        self.allowed, self.gamma = mdp.allowed, mdp.gamma
        self.states: list[np.ndarray] = []
        self.actions: list[np.ndarray] = []

    def reset(self, rng: Any = None, size: int | None = None) -> np.ndarray:
        return self.mdp.reset(rng, size)

    def step(self, s: np.ndarray, a: np.ndarray, rng: Any = None) -> tuple:
        self.states.append(np.array(s, copy=True))
        self.actions.append(np.array(a, copy=True))
        return self.mdp.step(s, a, rng)

    def path(self) -> tuple[np.ndarray, np.ndarray]:
        """The states and actions of the one run's steps, in order."""
        return np.concatenate(self.states), np.concatenate(self.actions)


def _increment_arrows(ax: Axes, mdp: FiniteMDP, dQ: np.ndarray, top: float) -> None:
    """An arrow in the direction of each increased action, longer for larger increments.

    The length is 0.2 + 0.3 dQ / ``top`` of a cell, so that the smallest increments of
    Sarsa(lambda) (alpha (gamma lambda)^k far back along the path) still show.
    """
    s, a = np.nonzero(dQ > 0)
    cells = _cells(mdp)[s]
    d = np.array([plot.DIRECTIONS[mdp.action_labels[i]] for i in a]).reshape(-1, 2)
    length = 0.2 + 0.3 * dQ[s, a] / top
    ax.quiver(
        cells[:, 1],
        cells[:, 0],
        d[:, 0] * length,
        -d[:, 1] * length,
        angles="xy",
        scale_units="xy",
        scale=1,
        pivot="tail",
        width=0.006,
        headwidth=3.5,
        headlength=3.5,
        headaxislength=3,
        color="C3",
        zorder=4,
    )


def sarsa_lambda_traces(
    *, rng: RNGLike = None, n: int = 10, lam: float = 0.9, alpha: float = 0.5
) -> FigureResult:
    """Example 12.1: the action values one episode increases, by Sarsa, n-step Sarsa, Sarsa(lambda).

    One episode on :data:`TRACES_MAP` (reward +1 on reaching G, 0 otherwise, gamma = 1,
    initial values 0, epsilon = 0.1) with the same seed for the three methods, so they walk
    the same path (see the module's docstring). One-step Sarsa increases only the value of
    the last action, n-step Sarsa the last n, and Sarsa(lambda) (replacing traces) every
    action of the path, by alpha (gamma lambda)^k for the pair last visited k steps before
    the end. Arrows point in the direction of the increased actions, their lengths in
    increasing with the increments (the cells are shaded by their largest increment).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator of the episode (one seed, shared by the three methods).
    n : int
        The n of n-step Sarsa (10 in the book).
    lam : float
        The lambda of Sarsa(lambda) (0.9 in the book).
    alpha : float
        The step size of all three methods, in (0, 1].

    Returns
    -------
    FigureResult
        ``data``: ``states`` and ``actions`` (T,), the episode's steps; ``increments`` (3, S,
        A), the increase of each action value by one-step Sarsa, n-step Sarsa and
        Sarsa(lambda); ``same_path``, whether the three methods walked the same path.
    """
    mdp = envs.from_ascii(TRACES_MAP, step_reward=0.0, rewards={"G": 1.0}, name="traces-grid")
    seed = np.random.SeedSequence(int(np.random.default_rng(rng).integers(2**63)))
    runs: tuple[tuple[str, Callable[..., ControlResult], dict[str, Any]], ...] = (
        ("one-step Sarsa", td.sarsa, {}),
        (f"{n}-step Sarsa", td.n_step_sarsa, {"n": n}),
        (rf"Sarsa($\lambda$), $\lambda$ = {lam:g}", td.sarsa, {"lam": lam}),
    )
    increments, paths = [], []
    for _, method, params in runs:
        recorder = _Recorder(mdp)
        result = method(
            recorder,
            episodes=1,
            alpha=alpha,
            epsilon=EPSILON,
            gamma=1.0,
            rng=np.random.default_rng(seed),
            **params,
        )
        increments.append(result.Q)  # the values started at 0
        paths.append(recorder.path())
    states, actions = paths[0]
    same = all(np.array_equal(states, s) and np.array_equal(actions, a) for s, a in paths)
    goal = tuple(_cells(mdp)[np.flatnonzero(mdp.terminal)[0]])
    cells = np.vstack([_cells(mdp)[states], [goal]])
    fig = Figure(figsize=(15, 3.3), layout="constrained")
    axes = fig.subplots(1, 4)
    _blank_grid(axes[0], mdp, title=f"Path taken ({len(states)} steps)")
    segments = np.stack([cells[:-1], cells[1:]], axis=1)[..., ::-1]  # (x, y) = (col, row)
    line = LineCollection(list(segments), cmap="viridis_r", linewidths=2.5, capstyle="round")
    line.set_array(np.arange(len(states)))
    axes[0].add_collection(line)
    axes[0].set_xlabel("yellow: first steps, dark: last steps")
    top = max(float(dQ.max()) for dQ in increments)
    for ax, (label, _, _), dQ in zip(axes[1:], runs, increments, strict=True):
        image = plot.value_grid(
            mdp, dQ.max(axis=1), ax=ax, annotate=False, cmap="Blues", title=f"increased by {label}"
        )
        image.set_clim(0, 2 * top)  # light shades, so that the arrows read
        _increment_arrows(ax, mdp, dQ, top)
        count = int((dQ > 0).sum())
        ax.set_xlabel(f"{count} action value{'s' if count > 1 else ''} increased")
    for ax in axes:
        _mark(ax, {"S": tuple(_cells(mdp)[states[0]]), "G": goal})
    fig.suptitle(
        rf"Example 12.1: traces in a gridworld (one episode, $\alpha$ = {alpha:g}, "
        rf"reward 1 at G, 0 otherwise)"
    )
    data = {
        "states": states,
        "actions": actions,
        "increments": np.stack(increments),
        "same_path": np.array(same),
    }
    return FigureResult(fig, data)


FIGURES = (
    FigureSpec(
        "td-windy-gridworld",
        "Sarsa on the windy gridworld, with king's moves",
        "Example 6.5, section 6.4",
        windy_gridworld,
        full={"runs": 100, "episodes": 170},
        quick={"runs": 20, "episodes": 170},
        book=BookSize({"runs": 1, "episodes": 170}),
    ),
    FigureSpec(
        "td-cliff-walking",
        "Cliff walking: Sarsa against Q-learning",
        "Example 6.6, section 6.5",
        cliff_walking,
        full={"runs": 1000, "episodes": 500},
        quick={"runs": 100, "episodes": 500},
        book=BookSize({"runs": None, "episodes": 500}),
    ),
    FigureSpec(
        "td-interim-asymptotic",
        "Interim and asymptotic performance of TD control methods on cliff walking",
        "Figure 6.3, section 6.6",
        interim_asymptotic,
        full={
            "interim_runs": 5000,
            "interim_episodes": 100,
            "asymptotic_runs": 10,
            "asymptotic_episodes": 3000,
        },
        quick={
            "interim_runs": 100,
            "interim_episodes": 100,
            "asymptotic_runs": 10,
            "asymptotic_episodes": 200,
            "alphas": (0.2, 0.6, 1.0),
        },
        book=BookSize(
            {
                "interim_runs": 50_000,
                "interim_episodes": 100,
                "asymptotic_runs": 10,
                "asymptotic_episodes": 100_000,
            },
            "A tenth of the book's interim runs and 3% of its asymptotic episodes, so that the "
            "figure takes about three minutes on one core; the book's sizes would take about a "
            "quarter of an hour for the interim study and about an hour for the asymptotic one "
            "(Sarsa at alpha = 1 keeps getting worse and its episodes longer, some 200 steps "
            "by episode 5,000). The book averages every episode of its asymptotic runs; here "
            "the second half of each run, the first half discarded as the learning transient.",
        ),
    ),
    FigureSpec(
        "td-maximization-bias",
        "Maximization bias: Q-learning against Double Q-learning",
        "Figure 6.5, section 6.7",
        maximization_bias,
        full={"runs": 10_000, "episodes": 300},
        quick={"runs": 1000, "episodes": 300},
        book=BookSize({"runs": 10_000, "episodes": 300}),
    ),
    FigureSpec(
        "sarsa-lambda-traces",
        "Traces in a gridworld: one-step Sarsa, n-step Sarsa and Sarsa(lambda)",
        "Example 12.1, section 12.7",
        sarsa_lambda_traces,
        full={"n": 10, "lam": 0.9},
        quick={"n": 10, "lam": 0.9},
        seed=25,  # an episode of 36 steps, short enough to draw (the figure's one random draw)
        book=BookSize(remark="One episode, as in the book."),
    ),
)
