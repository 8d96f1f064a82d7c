"""Chapter-2 workloads: ``rlbook.bandits`` (runs in lockstep) against a per-run Python loop.

Two workloads, at the book's full size (2000 runs x 1000 steps on the 10-armed testbed):

(a) Figure 2.2: epsilon-greedy with sample averages at epsilon = 0, 0.01 and 0.1, through
    ``rl.bandits.epsilon_greedy(..., runs=2000)``;
(b) Figure 2.6: the parameter study (epsilon-greedy, gradient bandit, UCB and optimistic
    greedy over their grids of powers of two, 25 settings), through the figure function
    ``rl.figures.ch02_bandits.parameter_study`` (drawing included, a few hundredths of a second).

The loop is the classic textbook way of writing the same methods: for each run, for each
step, choose an action with numpy scalar operations and update the estimate of that action.
It is too slow to run 2000 times per setting, so it runs a subset of the runs
(``--loop-runs``) and its time is scaled linearly to the full run count; runs are
independent and each costs the same, so the scaling is exact up to timer noise. The loop's
mean reward is printed beside rlbook's as a check that both compute the same method.

Repeats of the two are interleaved (alternating which goes first), so drift of the host
affects both alike, and the medians are reported.

Run from the repository root:

    python benchmarks/bench_bandits.py [--repeats R] [--loop-runs N] [--study-loop-runs N]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout, without installing the package
    sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")

import rlbook as rl  # noqa: E402
from rlbook.figures import ch02_bandits as figures  # noqa: E402

K = 10
RUNS = 2000
STEPS = 1000


def greedy_action(values: np.ndarray, rng: np.random.Generator) -> int:
    """The action of largest value, ties broken at random (as rlbook does)."""
    best = np.flatnonzero(values == values.max())
    return int(best[0] if best.size == 1 else rng.choice(best))


def loop_epsilon_greedy(
    steps: int,
    rng: np.random.Generator,
    *,
    epsilon: float,
    alpha: float | None = None,
    initial: float = 0.0,
) -> np.ndarray:
    """One run of epsilon-greedy on a fresh testbed problem; the reward of each step."""
    q_star = rng.normal(0.0, 1.0, K)
    Q = np.full(K, initial)
    N = np.zeros(K)
    rewards = np.empty(steps)
    for t in range(steps):
        a = int(rng.integers(K)) if rng.random() < epsilon else greedy_action(Q, rng)
        R = q_star[a] + rng.normal()
        N[a] += 1
        Q[a] += (1.0 / N[a] if alpha is None else alpha) * (R - Q[a])
        rewards[t] = R
    return rewards


def loop_ucb(steps: int, rng: np.random.Generator, *, c: float) -> np.ndarray:
    """One run of UCB with sample averages; untried actions come first."""
    q_star = rng.normal(0.0, 1.0, K)
    Q = np.zeros(K)
    N = np.zeros(K)
    rewards = np.empty(steps)
    for t in range(steps):
        if N.min() == 0:
            a = greedy_action(-N, rng)  # one of the untried actions
        else:
            a = greedy_action(Q + c * np.sqrt(math.log(t + 1) / N), rng)
        R = q_star[a] + rng.normal()
        N[a] += 1
        Q[a] += (R - Q[a]) / N[a]
        rewards[t] = R
    return rewards


def loop_gradient_bandit(steps: int, rng: np.random.Generator, *, alpha: float) -> np.ndarray:
    """One run of the gradient bandit with the average-reward baseline."""
    q_star = rng.normal(0.0, 1.0, K)
    H = np.zeros(K)
    baseline = 0.0
    rewards = np.empty(steps)
    for t in range(steps):
        pi = np.exp(H - H.max())
        pi /= pi.sum()
        a = int(rng.choice(K, p=pi))
        R = q_star[a] + rng.normal()
        if t == 0:
            baseline = R  # the mean of the rewards before this one, R_1 at the first step
        H -= alpha * (R - baseline) * pi
        H[a] += alpha * (R - baseline)
        baseline += (R - baseline) / (t + 1)
        rewards[t] = R
    return rewards


def loop_method(name: str, value: float) -> Callable[[int, np.random.Generator], np.ndarray]:
    """The loop version of Figure 2.6's method ``name`` at parameter ``value``."""
    if name == "epsilon_greedy":
        return lambda steps, rng: loop_epsilon_greedy(steps, rng, epsilon=value)
    if name == "gradient_bandit":
        return lambda steps, rng: loop_gradient_bandit(steps, rng, alpha=value)
    if name == "ucb":
        return lambda steps, rng: loop_ucb(steps, rng, c=value)
    return lambda steps, rng: loop_epsilon_greedy(steps, rng, epsilon=0.0, alpha=0.1, initial=value)


def study_settings() -> list[tuple[str, float]]:
    """The 25 (method, parameter) settings of Figure 2.6, from the figure's own grids."""
    return [
        (name, 2.0**power)
        for name, _, lo, hi in figures.FIGURE_2_6_GRIDS
        for power in range(lo, hi + 1)
    ]


def vectorised_figure_2_2(seed: int) -> float:
    """Figure 2.2 through rlbook; returns the mean reward of epsilon = 0.1."""
    problem = rl.bandits.make("testbed")
    rngs = np.random.default_rng(seed).spawn(len(figures.FIGURE_2_2_EPSILONS))
    results = [
        rl.bandits.epsilon_greedy(problem, steps=STEPS, epsilon=eps, runs=RUNS, rng=r)
        for eps, r in zip(figures.FIGURE_2_2_EPSILONS, rngs, strict=True)
    ]
    return float(results[-1].rewards.mean())


def loop_figure_2_2(seed: int, runs: int) -> float:
    """Figure 2.2 with the per-run loop on ``runs`` runs; the mean reward of epsilon = 0.1."""
    rng = np.random.default_rng(seed)
    means = []
    for eps in figures.FIGURE_2_2_EPSILONS:
        means.append(np.mean([loop_epsilon_greedy(STEPS, rng, epsilon=eps) for _ in range(runs)]))
    return float(means[-1])


def vectorised_study(seed: int) -> float:
    """Figure 2.6 through the figure function; the mean reward over all 25 settings."""
    data = figures.parameter_study(rng=seed, runs=RUNS, steps=STEPS).data
    return float(np.mean(np.concatenate([data[name] for name, *_ in figures.FIGURE_2_6_GRIDS])))


def loop_study(seed: int, runs: int) -> float:
    """Figure 2.6 with the per-run loop on ``runs`` runs per setting; the overall mean."""
    rng = np.random.default_rng(seed)
    means = []
    for name, value in study_settings():
        method = loop_method(name, value)
        means.append(np.mean([method(STEPS, rng).mean() for _ in range(runs)]))
    return float(np.mean(means))


def interleaved(
    runners: dict[str, Callable[[int], float]], repeats: int
) -> tuple[dict[str, list[float]], dict[str, list[float]]]:
    """Time each runner ``repeats`` times, alternating which goes first; times and values."""
    times: dict[str, list[float]] = {name: [] for name in runners}
    values: dict[str, list[float]] = {name: [] for name in runners}
    for repeat in range(repeats):
        names = list(runners) if repeat % 2 == 0 else list(runners)[::-1]
        for name in names:
            start = time.perf_counter()
            values[name].append(runners[name](repeat))
            times[name].append(time.perf_counter() - start)
    return times, values


def report(title: str, times, values, scale: float, loop_runs: int, what: str) -> None:
    """Print the medians of one workload, the loop's scaled to the full run count."""
    ours_name, loop_name = list(times)
    ours = float(np.median(times[ours_name]))
    loop_measured = float(np.median(times[loop_name]))
    loop = loop_measured * scale
    print(title)
    print(f"  {ours_name:34s} {ours:9.2f} s   ({what} {np.mean(values[ours_name]):.3f})")
    print(
        f"  {loop_name:34s} {loop:9.2f} s   ({what} {np.mean(values[loop_name]):.3f}; "
        f"measured {loop_measured:.2f} s on {loop_runs} runs, x {scale:g} to {RUNS})"
    )
    print(f"  {'loop / rlbook':34s} {loop / ours:9.1f}x")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--loop-runs", type=int, default=100, help="loop runs timed, (a)")
    parser.add_argument("--study-loop-runs", type=int, default=20, help="loop runs timed, (b)")
    parser.add_argument("--skip-study", action="store_true", help="only workload (a)")
    args = parser.parse_args(argv)

    print(
        f"10-armed testbed, {RUNS} runs x {STEPS} steps; {args.repeats} interleaved repeats, "
        "medians; the loop is timed on a subset of runs and scaled linearly to 2000"
    )
    print(f"Python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} CPUs")
    times, values = interleaved(
        {
            "rl.bandits.epsilon_greedy": vectorised_figure_2_2,
            "per-run Python loop": lambda seed: loop_figure_2_2(seed, args.loop_runs),
        },
        args.repeats,
    )
    report(
        "(a) Figure 2.2: epsilon-greedy, epsilon = 0, 0.01, 0.1 (3 x 2000 runs)",
        times,
        values,
        RUNS / args.loop_runs,
        args.loop_runs,
        "mean reward, eps 0.1",
    )
    if not args.skip_study:
        times, values = interleaved(
            {
                "rl.figures...parameter_study": vectorised_study,
                "per-run Python loop": lambda seed: loop_study(seed, args.study_loop_runs),
            },
            args.repeats,
        )
        report(
            f"(b) Figure 2.6: parameter study, {len(study_settings())} settings x 2000 runs",
            times,
            values,
            RUNS / args.study_loop_runs,
            args.study_loop_runs,
            "mean reward, all settings",
        )
    print("reproduce: python benchmarks/bench_bandits.py")


if __name__ == "__main__":
    main()
