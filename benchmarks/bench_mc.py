"""Wall-clock time of the Monte Carlo methods at the sizes of the chapter-5 figures.

Each case is one call of ``rlbook.mc`` with many runs in lockstep; the runs' episodes are
independent, so for prediction they pool into one estimate (``result.pooled()``) and
1000 runs x 500 episodes are the 500,000 episodes of Figure 5.1:

* Figure 5.1: ``prediction`` of "stick on 20 or 21" on blackjack, 1000 runs x 500 episodes;
* Figure 5.2: ``exploring_starts`` on blackjack, 100 runs x 5000 episodes;
* Figure 5.3: ``off_policy_prediction`` of state (13, 2, usable ace), 100 runs x 10,000
  episodes, weighted and ordinary importance sampling;
* Figure 5.4: ordinary importance sampling on the one-state MDP of Example 5.5, 10^6
  episodes as 10,000 runs x 100 (chunks a figure concatenates into 10 long runs).

Run from the repository root:

    python benchmarks/bench_mc.py [--repeats R]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout, without installing the package
    sys.path.insert(0, str(ROOT))

import rlbook as rl  # noqa: E402


def stick_on_20(mdp: rl.FiniteMDP) -> np.ndarray:
    """Stick on 20 or 21, hit below (the naturals stick)."""
    pi = np.zeros((mdp.n_states, 2))
    for s, label in enumerate(mdp.state_labels):
        sticks = not (isinstance(label, tuple) and len(label) == 3) or label[0] >= 20
        pi[s, 0 if sticks else 1] = 1.0
    return pi


def one_state_mdp() -> rl.FiniteMDP:
    """Example 5.5: left stays w.p. 0.9 (reward 0) or ends w.p. 0.1 (+1); right ends (0)."""
    P = np.zeros((2, 2, 2))
    P[0, 0], P[0, 1] = [0.9, 0.1], [0.0, 1.0]
    R = np.zeros((2, 2, 2))
    R[0, 0, 1] = 1.0
    return rl.FiniteMDP.from_arrays(P, R, gamma=1.0, initial=[1.0, 0.0], terminal=[False, True])


def cases() -> dict:
    blackjack = rl.envs.make("blackjack")
    pi, b = stick_on_20(blackjack), rl.policy.uniform(blackjack)
    decisions = [x for x in blackjack.state_labels if isinstance(x, tuple) and len(x) == 3]
    start = (13, 2, True)
    game = blackjack.with_initial(start)
    one = one_state_mdp()
    left = np.array([[1.0, 0.0], [1.0, 0.0]])
    return {
        "Figure 5.1 prediction, 1000 x 500": lambda: rl.mc.prediction(
            blackjack, pi, episodes=500, runs=1000, rng=0
        ),
        "Figure 5.2 exploring starts, 100 x 5000": lambda: rl.mc.exploring_starts(
            blackjack, episodes=5000, runs=100, starts=decisions, rng=0
        ),
        "Figure 5.3 weighted IS, 100 x 10,000": lambda: rl.mc.off_policy_prediction(
            game, pi, b, episodes=10_000, runs=100, history=[start], rng=0
        ),
        "Figure 5.3 ordinary IS, 100 x 10,000": lambda: rl.mc.off_policy_prediction(
            game, pi, b, episodes=10_000, runs=100, weighted=False, history=[start], rng=0
        ),
        "Figure 5.4 ordinary IS, 10,000 x 100": lambda: rl.mc.off_policy_prediction(
            one,
            left,
            rl.policy.uniform(one),
            episodes=100,
            runs=10_000,
            weighted=False,
            history=[0],
            rng=0,
        ),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    for name, call in cases().items():
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            result = call()
            times.append(time.perf_counter() - start)
        episodes = result.returns.size
        steps = int(result.lengths.sum())
        print(f"{name:42s} {np.median(times):6.2f} s  ({episodes:,} episodes, {steps:,} steps)")


if __name__ == "__main__":
    main()
