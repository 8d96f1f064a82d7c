"""Prediction figures of chapters 6 and 7: TD(0), batch updating and n-step TD on random walks.

Each function calls the public API (``rl.td``, ``rl.mc``, ``rl.dp``, ``rl.plot``) and returns
the Figure with the numbers it drew; the true values are those of
``rl.dp.exact_policy_evaluation`` for the equiprobable policy, and every RMS error is over
the non-terminal states.

Common random numbers: a prediction method's episodes depend only on its seed (the policy is
fixed and ``rl.td`` and ``rl.mc`` draw in the same order), so the curves of Example 6.2 and
Figure 6.2 restart from one child seed of ``rng`` and see the same episodes: TD and MC are
compared on the same data, and what separates their curves is the method. The single run of
Example 6.2's left panel has a seed of its own. Figure 7.2 is one
:func:`rlbook.experiment.sweep` (:mod:`rlbook.figures._sweeps`), every (n, alpha) point with
its own runs.

Examples
--------
>>> from rlbook.figures import ch06_td as chapter6
>>> result = chapter6.random_walk_td(rng=0, runs=5, episodes=20)
>>> result.data["estimates"].shape, result.data["td_rms"].shape
((3, 5), (3, 21))
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from rlbook import dp, envs, mc, plot, td
from rlbook import policy as pol
from rlbook._validation import RNGLike
from rlbook.figures import BookSize, FigureResult, FigureSpec
from rlbook.figures._seeds import restart_seed, shared_seed
from rlbook.figures._sweeps import SWEEP_ALPHAS, sweep_figure

#: The episodes after which Example 6.2's left panel shows the TD(0) estimates.
EXAMPLE_6_2_SNAPSHOTS = (0, 1, 10, 100)

#: The step sizes of Example 6.2's right panel: TD(0), then constant-alpha MC.
EXAMPLE_6_2_TD_ALPHAS = (0.05, 0.1, 0.15)
EXAMPLE_6_2_MC_ALPHAS = (0.01, 0.02, 0.03, 0.04)

#: The n of Figure 7.2.
FIGURE_7_2_NS = tuple(2**k for k in range(10))

#: The state labels of the 5-state walk.
WALK_LABELS = ("A", "B", "C", "D", "E")


def _walk_5() -> tuple:
    """The 5-state walk of Example 6.2, pi, v_pi and the non-terminal states (a mask)."""
    mdp = envs.make("random-walk")
    pi = pol.uniform(mdp)
    return mdp, pi, dp.exact_policy_evaluation(mdp, pi).V, ~np.asarray(mdp.terminal)


def random_walk_td(*, rng: RNGLike = None, runs: int = 100, episodes: int = 100) -> FigureResult:
    """Example 6.2: TD(0) on the 5-state random walk, and TD(0) against constant-alpha MC.

    Left: the estimates of one run of TD(0) (alpha = 0.1) after 0, 1, 10 and 100 episodes,
    with the true values 1/6 .. 5/6. Right: the RMS error, averaged over ``runs`` runs,
    after every episode, for TD(0) at alpha = 0.05, 0.1, 0.15 and every-visit constant-alpha
    MC (eq. 6.1) at alpha = 0.01 .. 0.04. All values start at 0.5, as in the book.

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator: one child seed for the single run, one shared by the curves.
    runs : int
        Runs averaged in the right panel (100 in the book).
    episodes : int
        Episodes of every run (100 in the book).

    Returns
    -------
    FigureResult
        ``data``: ``snapshots``, the episodes shown on the left (those <= ``episodes``),
        ``estimates`` (snapshots, 5) and ``true_values`` (5,); ``episodes`` 0 ..
        ``episodes``, ``td_alpha`` with ``td_rms`` (3, episodes + 1) and ``mc_alpha`` with
        ``mc_rms`` (4, episodes + 1), the mean errors drawn.
    """
    mdp, pi, v_true, states = _walk_5()
    initial = 0.5
    single, shared = np.random.default_rng(rng).spawn(2)
    seed = restart_seed(shared)  # every curve restarts from it: the same episodes
    one = td.prediction(mdp, pi, episodes=episodes, alpha=0.1, initial=initial, rng=single)
    snapshots = [k for k in EXAMPLE_6_2_SNAPSHOTS if k <= episodes]
    estimates = one.history[snapshots][:, states]
    fig = Figure(figsize=(12, 4.6), layout="constrained")
    left, right = fig.subplots(1, 2)
    x = np.arange(len(WALK_LABELS))
    for k, V in zip(snapshots, estimates, strict=True):
        left.plot(x, V, marker="o", markersize=4, label=f"{k}")
    left.plot(x, v_true[states], color="k", marker="o", markersize=4, label="true values")
    left.set_xticks(x, WALK_LABELS)
    left.set_xlabel("State")
    left.set_ylabel("Estimated value")
    left.set_ylim(0, 1)
    left.legend(title="episodes", frameon=False, loc="upper left")
    left.set_title(r"TD(0), $\alpha = 0.1$, one run")
    td_rms = []
    for i, alpha in enumerate(EXAMPLE_6_2_TD_ALPHAS):
        result = td.prediction(
            mdp, pi, episodes=episodes, alpha=alpha, initial=initial, runs=runs, rng=seed
        )
        error = result.rms_error(v_true, states)
        plot.learning_curve(
            error,
            np.arange(episodes + 1),
            ax=right,
            color=f"C{i}",
            label=rf"TD, $\alpha = {alpha:g}$",
        )
        td_rms.append(error.mean(axis=0))
    mc_rms = []
    for i, alpha in enumerate(EXAMPLE_6_2_MC_ALPHAS, start=len(EXAMPLE_6_2_TD_ALPHAS)):
        result = mc.prediction(
            mdp,
            pi,
            episodes=episodes,
            alpha=alpha,
            first_visit=False,
            initial=initial,
            runs=runs,
            rng=seed,
        )
        error = result.rms_error(v_true, states)
        line, _ = plot.learning_curve(
            error,
            np.arange(episodes + 1),
            ax=right,
            color=f"C{i}",
            label=rf"MC, $\alpha = {alpha:g}$",
        )
        line.set_linestyle("--")
        mc_rms.append(error.mean(axis=0))
    right.set_xlim(0, episodes)
    right.set_ylim(bottom=0)
    right.set_xlabel("Walks / Episodes")
    right.set_ylabel("Empirical RMS error,\naveraged over states")
    right.legend(frameon=False, ncols=2)
    right.set_title(f"RMS error of TD(0) and constant-α MC ({runs} runs)")
    fig.suptitle("Example 6.2: the 5-state random walk (values start at 0.5)")
    data = {
        "snapshots": np.array(snapshots),
        "estimates": estimates,
        "true_values": v_true[states],
        "episodes": np.arange(episodes + 1),
        "td_alpha": np.array(EXAMPLE_6_2_TD_ALPHAS),
        "td_rms": np.stack(td_rms),
        "mc_alpha": np.array(EXAMPLE_6_2_MC_ALPHAS),
        "mc_rms": np.stack(mc_rms),
    }
    return FigureResult(fig, data)


def batch_updating(
    *,
    rng: RNGLike = None,
    runs: int = 100,
    episodes: int = 100,
    alpha: float = 0.001,
    tol: float = 1e-6,
) -> FigureResult:
    """Figure 6.2: batch TD(0) against batch constant-alpha MC on the 5-state random walk.

    After every episode, all the episodes seen so far are swept with a small alpha until V
    converges (:func:`rlbook.td.batch_prediction`). The values start at 0.5, as in Example
    6.2 (the book does not restate them for Figure 6.2; its curves start near 0.24, the
    error of 0.5 everywhere). Both methods play the same episodes (one shared seed).

    Parameters
    ----------
    rng : None, int or numpy.random.Generator
        Seed or generator of the one child seed both methods restart from.
    runs : int
        Runs averaged (100 in the book).
    episodes : int
        Episodes of every run (100 in the book).
    alpha : float
        Step size of the sweeps (0.001 in the book); the fixed points do not depend on it.
    tol : float
        The sweeps after an episode stop when no value changes by ``tol``.

    Returns
    -------
    FigureResult
        ``data``: ``episodes`` 0 .. ``episodes``, ``td_rms`` and ``mc_rms`` (episodes + 1,),
        the mean errors drawn, and ``converged``, whether every sweep met ``tol``.
    """
    mdp, pi, v_true, states = _walk_5()
    seed = shared_seed(rng)
    fig = Figure(figsize=(7.5, 4.8), layout="constrained")
    ax = fig.subplots()
    data: dict[str, np.ndarray] = {"episodes": np.arange(episodes + 1)}
    converged = True
    for method, label in (("td", "batch TD"), ("mc", "batch MC")):
        result = td.batch_prediction(
            mdp,
            pi,
            episodes=episodes,
            alpha=alpha,
            method=method,
            tol=tol,
            initial=0.5,
            runs=runs,
            rng=seed,
        )
        error = result.rms_error(v_true, states)
        plot.learning_curve(error, np.arange(episodes + 1), ax=ax, label=label)
        data[f"{method}_rms"] = error.mean(axis=0)
        converged &= bool(result.converged.all())
    data["converged"] = np.array(converged)
    ax.set_xlim(0, episodes)
    top = 0.25  # the book's scale; the errors after the first few episodes are above it
    ax.set_ylim(0, top)
    above = np.flatnonzero((data["td_rms"] > top) | (data["mc_rms"] > top))
    if above.size:
        high = max(data["td_rms"].max(), data["mc_rms"].max())
        ax.text(
            0.1,
            0.95,
            f"off the scale: errors up to {high:.2f} within the first {above[-1]} episodes",
            transform=ax.transAxes,
            fontsize=8,
            va="top",
        )
    ax.set_xlabel("Walks / Episodes")
    ax.set_ylabel("RMS error,\naveraged over states")
    ax.legend(frameon=False)
    ax.set_title(
        rf"Figure 6.2: batch training on the random walk ($\alpha = {alpha:g}$, "
        f"{runs} runs)"
    )
    return FigureResult(fig, data)


def nstep_random_walk(
    *,
    rng: RNGLike = None,
    runs: int = 100,
    episodes: int = 10,
    alphas: tuple[float, ...] = SWEEP_ALPHAS,
) -> FigureResult:
    """Figure 7.2: n-step TD on the 19-state random walk, error against alpha for each n.

    For n = 1, 2, 4, ..., 512, the RMS error over the 19 states, averaged over the first
    ``episodes`` episodes and ``runs`` runs, at each step size; values start at 0. Large n
    with large alpha diverges: those points are inf or nan in the data and leave the
    book's y range 0.25 .. 0.55.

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
        ``data``: ``n`` (10,), ``alphas`` (A,) and ``rms`` (10, A), the mean errors.
    """
    return sweep_figure(
        td.n_step_prediction,
        "n",
        FIGURE_7_2_NS,
        [f"n = {n}" for n in FIGURE_7_2_NS],
        "Figure 7.2: n-step TD",
        rng=rng,
        runs=runs,
        episodes=episodes,
        alphas=alphas,
    )


FIGURES = (
    FigureSpec(
        "td-random-walk",
        "TD(0) on the random walk, and TD(0) against constant-alpha MC",
        "Example 6.2, section 6.2",
        random_walk_td,
        full={"runs": 100, "episodes": 100},
        quick={"runs": 50, "episodes": 100},
        book=BookSize({"runs": 100, "episodes": 100}),
    ),
    FigureSpec(
        "td-batch-updating",
        "Batch TD(0) against batch constant-alpha MC on the random walk",
        "Figure 6.2, section 6.3",
        batch_updating,
        full={"runs": 100, "episodes": 100},
        quick={"runs": 30, "episodes": 50, "tol": 1e-5},
        book=BookSize({"runs": 100, "episodes": 100}),
    ),
    FigureSpec(
        "nstep-random-walk",
        "n-step TD on the 19-state random walk: error against the step size",
        "Figure 7.2, section 7.1",
        nstep_random_walk,
        full={"runs": 100, "episodes": 10},
        quick={"runs": 30, "episodes": 10, "alphas": (0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0)},
        book=BookSize({"runs": 100, "episodes": 10}),
    ),
)
