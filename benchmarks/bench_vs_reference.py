"""Each learning method in lockstep against its plain single-run version in ``rl.reference``.

``rlbook.reference`` holds the book's boxed algorithms written as plain Python loops over one
run (what a student writes, and what the fast code is tested against). Here each method plays
the same task with the same hyperparameters both ways, in this process, one after the other:

* control (Sarsa, Q-learning, Expected Sarsa, n-step Sarsa, Sarsa(lambda), Q(lambda)) on
  cliff walking (Example 6.6), epsilon = 0.1, alpha = 0.5 (lambda = 0.9, n = 4);
* prediction (n-step TD, TD(lambda), true online TD(lambda), the offline lambda-return) on the
  19-state random walk of Figure 7.2, alpha = 0.2 (n = 4, lambda = 0.8).

The figure of merit is episodes per CPU second (``time.process_time``). Both ways play runs of
``--episodes`` episodes of the same method with the same settings, so their episodes have one
distribution: the reference ``--reference-runs`` runs (one call each, seeds 0, 1, ...), the
lockstep method ``--runs`` runs in one call. "x reference" is the ratio of the two rates.

Run from the repository root (a minute or two; run it alone):

    python benchmarks/bench_vs_reference.py [--runs 1000] [--episodes 100] [--reference-runs 10]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout, without installing the package
    sys.path.insert(0, str(ROOT))

import rlbook as rl  # noqa: E402

CONTROL = {  # name: (lockstep method, reference, options)
    "sarsa": (rl.td.sarsa, rl.reference.control.sarsa, {}),
    "q_learning": (rl.td.q_learning, rl.reference.control.q_learning, {}),
    "expected_sarsa": (rl.td.expected_sarsa, rl.reference.control.expected_sarsa, {}),
    "n_step_sarsa(n=4)": (rl.td.n_step_sarsa, rl.reference.control.n_step_sarsa, {"n": 4}),
    "sarsa(lam=0.9)": (rl.td.sarsa, rl.reference.control.sarsa_lambda, {"lam": 0.9}),
    "q_lambda(lam=0.9)": (rl.td.q_lambda, rl.reference.control.q_lambda, {"lam": 0.9}),
}

PREDICTION = {
    "n_step_prediction(n=4)": (rl.td.n_step_prediction, rl.reference.td.n_step_td, {"n": 4}),
    "prediction(lam=0.8)": (rl.td.prediction, rl.reference.td.td_lambda, {"lam": 0.8}),
    "true_online(lam=0.8)": (
        rl.td.true_online_prediction,
        rl.reference.td.true_online_td_lambda,
        {"lam": 0.8},
    ),
    "lambda_return(lam=0.8)": (
        rl.td.lambda_return_prediction,
        rl.reference.td.offline_lambda_return,
        {"lam": 0.8},
    ),
}


def cpu_seconds(function: Callable[..., Any], *args: Any, **kwargs: Any) -> float:
    """CPU seconds of one call ``function(*args, **kwargs)``."""
    start = time.process_time()
    function(*args, **kwargs)
    return time.process_time() - start


def main(argv: list[str] | None = None) -> None:
    """Time every method both ways and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--reference-runs", type=int, default=10)
    args = parser.parse_args(argv)
    cliff = rl.envs.make("cliff-walking")
    walk = rl.envs.make("random-walk", n=19, rewards=(-1.0, 1.0))
    pi = rl.policy.uniform(walk)
    print("| method | reference episodes/s | lockstep episodes/s | x reference |")
    print("|---|---|---|---|")
    cases = [
        (name, fast, slow, {"alpha": 0.5, "epsilon": 0.1, **options}, (cliff,))
        for name, (fast, slow, options) in CONTROL.items()
    ] + [
        (name, fast, slow, {"alpha": 0.2, **options}, (walk, pi))
        for name, (fast, slow, options) in PREDICTION.items()
    ]
    for name, fast, slow, options, problem in cases:
        plain = sum(
            cpu_seconds(slow, *problem, episodes=args.episodes, rng=seed, **options)
            for seed in range(args.reference_runs)
        )
        lockstep = cpu_seconds(
            fast, *problem, episodes=args.episodes, runs=args.runs, rng=1, **options
        )
        plain_rate = args.reference_runs * args.episodes / plain
        lockstep_rate = args.runs * args.episodes / lockstep
        print(
            f"| {name} | {plain_rate:,.0f} | {lockstep_rate:,.0f} | "
            f"{lockstep_rate / plain_rate:.0f} |",
            flush=True,
        )
    print()
    print(
        "reproduce: python benchmarks/bench_vs_reference.py "
        f"--runs {args.runs} --episodes {args.episodes} "
        f"--reference-runs {args.reference_runs}"
    )


if __name__ == "__main__":
    main()
