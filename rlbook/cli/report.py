"""What ``rlbook run`` and ``rlbook solve`` print, save as JSON and draw, per type of result.

:func:`report` takes a :class:`Run` (the algorithm, its problem, its result and the keyword
arguments it was called with) and hands it to the report of its result's type (``REPORTS``):
each ``report_<kind>(run)`` writes the summary to stdout, the JSON file and the picture when
they were asked for.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from rlbook.cli.catalogue import Algorithm
from rlbook.results import (
    ActorCriticResult,
    BanditResult,
    ControlResult,
    DPResult,
    PredictionResult,
)

#: Summaries are taken over this last fraction of the steps (or episodes).
TAIL = 0.1


@dataclasses.dataclass(frozen=True)
class Run:
    """One call of an algorithm from the command line, and what to do with its result.

    Attributes
    ----------
    algorithm : Algorithm
        The catalogue entry that was run.
    env : str
        The problem's name.
    problem : FiniteMDP or Bandit
        The problem it was run on.
    result : one of the types of :mod:`rlbook.results`
        What the algorithm returned.
    kwargs : dict
        The keyword arguments it was called with.
    json_path, plot_path : str or None
        Where to write the JSON summary and the picture, if asked.
    evaluated : ndarray or None
        The policy a prediction method evaluated (the random policy when None).
    """

    algorithm: Algorithm
    env: str
    problem: Any
    result: Any
    kwargs: dict[str, Any]
    json_path: str | None = None
    plot_path: str | None = None
    evaluated: np.ndarray | None = None

    @property
    def parameters(self) -> dict[str, Any]:
        """The keyword arguments as plain JSON values (the rng is reported as the seed)."""
        return {k: _plain(v) for k, v in self.kwargs.items() if k not in ("rng", "progress")}


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def _write_json(path: str, payload: dict[str, Any]) -> None:
    Path(path).write_text(json.dumps(payload, indent=1) + "\n")


def tail_mean(values: np.ndarray, level_z: float = 1.959964) -> tuple[float, float]:
    """Mean over the last 10% of axis -1 per run, then mean and 95% half-width over runs.

    Parameters
    ----------
    values : array, shape (runs, steps) or (steps,)
        One curve per run (rewards per step, returns per episode).
    level_z : float
        The normal quantile of the interval (1.96 for 95%).

    Returns
    -------
    mean, half_width : float
        The mean over runs of each run's tail mean, and the interval's half-width (0 for
        a single run).
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    start = int(np.floor(values.shape[-1] * (1 - TAIL)))
    per_run = values[..., start:].mean(axis=-1)
    half = level_z * per_run.std(ddof=1) / np.sqrt(per_run.size) if per_run.size > 1 else 0.0
    return float(per_run.mean()), float(half)


def _digits(V: np.ndarray) -> int:
    """Decimals to print values with: 2 below 10 in size, else 1."""
    return 2 if np.abs(V).max() < 10 else 1


# ---------------------------------------------------------------------- dynamic programming
def report_dp(run: Run) -> None:
    """Print the value table and greedy policy of a DP solve; save JSON and a picture.

    Parameters
    ----------
    run : Run
        A call whose result is a :class:`rlbook.results.DPResult`.
    """
    from rlbook.render import format_policy, format_values

    mdp, result = run.problem, run.result
    what = "improvement steps" if run.algorithm.name == "policy-iteration" else "sweeps"
    status = "converged" if result.converged else "did NOT converge"
    gamma = run.kwargs.get("gamma", mdp.gamma)
    print(
        f"{run.algorithm.name} on {run.env} ({mdp.n_states} states, {mdp.n_actions} actions, "
        f"gamma {gamma:g}): {status} after {result.iterations} {what} "
        f"(last change {result.delta:.3g})"
    )
    print("\nState values:")
    print(format_values(mdp, result.V, digits=_digits(result.V)))
    print("\nGreedy policy:")
    print(format_policy(mdp, result.policy))
    if run.json_path:
        _write_json(
            run.json_path,
            {
                "algorithm": run.algorithm.name,
                "env": run.env,
                "parameters": run.parameters,
                "iterations": int(result.iterations),
                "converged": bool(result.converged),
                "state_labels": [str(label) for label in mdp.state_labels],
                "action_labels": list(mdp.action_labels),
                "V": result.V.tolist(),
                "policy": result.policy.tolist(),
            },
        )
    if run.plot_path:
        _plot_dp(run, run.plot_path)


def _plot_dp(run: Run, path: str) -> None:
    from matplotlib.figure import Figure

    from rlbook import plot

    mdp, result = run.problem, run.result
    if mdp.grid_shape is not None:
        fig = Figure(figsize=(9, 4.2), layout="constrained")
        left, right = fig.subplots(1, 2)
        plot.value_grid(mdp, result.V, ax=left, title="state values")
        plot.policy_arrows(mdp, result.policy, ax=right, title="greedy policy")
    else:
        fig = Figure(figsize=(7, 4), layout="constrained")
        ax = fig.subplots()
        ax.plot(np.arange(mdp.n_states), result.V, marker=".")
        ax.set_xlabel("state index")
        ax.set_ylabel("value")
    fig.suptitle(f"{run.algorithm.name} on {run.env}")
    fig.savefig(path, dpi=110)


# ---------------------------------------------------------------------- bandits
def report_bandit(run: Run) -> None:
    """Print average reward and % optimal over the last 10% of steps with 95% intervals.

    Parameters
    ----------
    run : Run
        A call whose result is a :class:`rlbook.results.BanditResult`.
    """
    result = run.result
    rewards = np.atleast_2d(result.rewards)
    optimal = np.atleast_2d(result.optimal).astype(float)
    runs, steps = rewards.shape
    reward, reward_half = tail_mean(rewards)
    best, best_half = tail_mean(optimal)
    shown = ", ".join(f"{k}={v}" for k, v in run.parameters.items() if k not in ("runs", "steps"))
    print(f"{run.algorithm.name} on {run.env} ({shown}): {runs} runs x {steps} steps")
    print(f"over the last {TAIL:.0%} of steps (95% interval over runs):")
    print(f"  average reward   {reward:8.3f} ± {reward_half:.3f}")
    print(f"  % optimal action {100 * best:8.1f} ± {100 * best_half:.1f}")
    if run.json_path:
        _write_json(
            run.json_path,
            {
                "algorithm": run.algorithm.name,
                "env": run.env,
                "parameters": run.parameters,
                "summary": {
                    "average_reward": reward,
                    "average_reward_ci95": reward_half,
                    "optimal_fraction": best,
                    "optimal_fraction_ci95": best_half,
                    "over_last_steps": steps - int(np.floor(steps * (1 - TAIL))),
                },
                "average_reward": rewards.mean(axis=0).tolist(),
                "optimal_fraction": optimal.mean(axis=0).tolist(),
            },
        )
    if run.plot_path:
        _plot_bandit(run, run.plot_path, rewards, optimal)


def _plot_bandit(run: Run, path: str, rewards: np.ndarray, optimal: np.ndarray) -> None:
    from matplotlib.figure import Figure

    from rlbook import plot

    fig = Figure(figsize=(7, 6.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    plot.learning_curve(rewards, ax=top)
    plot.learning_curve(100 * optimal, ax=bottom)
    top.set_ylabel("Average reward")
    bottom.set_ylabel("% Optimal action")
    bottom.set_xlabel("Steps")
    fig.suptitle(f"{run.algorithm.name} on {run.env}, {rewards.shape[0]} runs (95% band)")
    fig.savefig(path, dpi=110)


# ---------------------------------------------------------------------- learning
def report_learning(run: Run) -> None:
    """Summarise a learning run: returns and lengths over the last 10% of episodes.

    Then the greedy policy and its values (control), the actor's policy and the critic's
    values (actor-critic), or the values and their error against the exact v_pi (prediction).

    Parameters
    ----------
    run : Run
        A call whose result is a :class:`rlbook.results.ControlResult`,
        :class:`rlbook.results.ActorCriticResult` or :class:`rlbook.results.PredictionResult`.
    """
    result = run.result
    returns = np.atleast_2d(result.returns)
    lengths = np.atleast_2d(result.lengths).astype(float)
    runs, episodes = returns.shape
    ret, ret_half = tail_mean(returns)
    length, length_half = tail_mean(lengths)
    shown = ", ".join(
        f"{k}={v}" for k, v in run.parameters.items() if k not in ("runs", "episodes")
    )
    print(
        f"{run.algorithm.name} on {run.env} ({shown}): {runs} runs x {episodes} episodes, "
        f"{int(lengths.sum()):,} steps"
    )
    print(f"over the last {TAIL:.0%} of episodes (95% interval over runs):")
    print(f"  return          {ret:9.3f} ± {ret_half:.3f}")
    print(f"  episode length  {length:9.2f} ± {length_half:.2f}")
    payload: dict[str, Any] = {
        "algorithm": run.algorithm.name,
        "env": run.env,
        "parameters": run.parameters,
        "summary": {
            "return": ret,
            "return_ci95": ret_half,
            "length": length,
            "length_ci95": length_half,
        },
        "returns": returns.mean(axis=0).tolist(),
        "lengths": lengths.mean(axis=0).tolist(),
    }
    if isinstance(result, ControlResult):
        payload.update(_greedy_of_q(run, result, runs))
    elif isinstance(result, ActorCriticResult):
        payload.update(_actor_and_critic(run, result, runs))
    else:
        payload.update(_estimated_values(run, result, runs))
    if run.json_path:
        _write_json(run.json_path, payload)
    if run.plot_path:
        _plot_learning(run, run.plot_path, returns)


def _greedy_of_q(run: Run, result: ControlResult, runs: int) -> dict[str, Any]:
    """Print the greedy policy of Q averaged over runs, and its values."""
    from rlbook.policy import greedy
    from rlbook.render import format_policy, format_values

    mdp = run.problem
    Q = result.Q if np.ndim(result.Q) == 2 else result.Q.mean(axis=0)
    V = np.where(mdp.allowed, Q, -np.inf).max(axis=-1)
    V = np.where(mdp.terminal, 0.0, V)
    policy = greedy(Q, mdp.allowed)
    print(f"\nGreedy policy of Q (mean over {runs} runs):")
    print(format_policy(mdp, policy))
    print("\nIts values max_a Q(s, a):")
    print(format_values(mdp, V, digits=_digits(V)))
    return {"V": V.tolist(), "policy": policy.tolist()}


def _actor_and_critic(run: Run, result: ActorCriticResult, runs: int) -> dict[str, Any]:
    """Print the softmax actor's most probable actions and the critic's state values."""
    from rlbook.render import format_policy, format_values

    mdp = run.problem
    pi = result.policy if np.ndim(result.policy) == 2 else result.policy.mean(axis=0)
    V = np.where(mdp.terminal, 0.0, np.atleast_2d(result.V).mean(axis=0))
    print(f"\nMost probable actions of the actor (policy averaged over {runs} runs):")
    print(format_policy(mdp, pi))
    print("\nThe critic's values V(s):")
    print(format_values(mdp, V, digits=_digits(V)))
    return {"V": V.tolist(), "policy": pi.tolist()}


def _estimated_values(run: Run, result: PredictionResult, runs: int) -> dict[str, Any]:
    """Print the estimated values and their RMS error against the exact v_pi of DP."""
    from rlbook import dp
    from rlbook import policy as pol
    from rlbook.render import format_values

    mdp = run.problem
    V = np.atleast_2d(result.V).mean(axis=0)
    uniform = pol.uniform(mdp)
    target = uniform if run.evaluated is None else run.evaluated
    which = "random" if np.allclose(target, uniform) else "target"
    exact = dp.exact_policy_evaluation(mdp, target).V
    error = float(np.sqrt(np.mean((V - exact)[~mdp.terminal] ** 2)))
    print(
        f"\nEstimated values of the {which} policy (mean over {runs} runs), "
        f"RMS error {error:.4f} against the exact v_pi:"
    )
    print(format_values(mdp, V, digits=2))
    return {"V": V.tolist(), "v_pi": exact.tolist(), "rms_error": error}


def _plot_learning(run: Run, path: str, returns: np.ndarray) -> None:
    from matplotlib.figure import Figure

    from rlbook import plot

    fig = Figure(figsize=(7, 4.2), layout="constrained")
    ax = fig.subplots()
    plot.learning_curve(returns, ax=ax)
    ax.set_xlabel("Episodes")
    ax.set_ylabel("Sum of rewards during episode")
    fig.suptitle(f"{run.algorithm.name} on {run.env}, {returns.shape[0]} runs (95% band)")
    fig.savefig(path, dpi=110)


#: The report of each type of result, tried in order (a subclass is reported as its base).
REPORTS: tuple[tuple[type | tuple[type, ...], Callable[[Run], None]], ...] = (
    (DPResult, report_dp),
    (BanditResult, report_bandit),
    ((ControlResult, ActorCriticResult, PredictionResult), report_learning),
)


def report(run: Run) -> None:
    """Print, save and draw ``run``'s result with the report of its type.

    Parameters
    ----------
    run : Run
        The call and its result.

    Raises
    ------
    TypeError
        For a result of a type no report knows.
    """
    for types, report_type in REPORTS:
        if isinstance(run.result, types):
            report_type(run)
            return
    raise TypeError(f"no report for a {type(run.result).__name__}")
