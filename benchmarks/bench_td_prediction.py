"""Wall-clock time of the TD prediction methods at the sizes of the chapter-6, 7 and 12 figures.

Figures 7.2, 12.3, 12.6 and 12.8 are sweeps over step sizes (and n or lambda) in which every
point is one call with 100 runs x 10 episodes on the 19-state random walk; this measures one
such call of each method (a whole figure is some hundreds of them). Figure 6.2 is one call
of batch TD(0) and one of batch MC with 100 runs x 100 episodes and alpha = 0.001 on the
5-state walk; Example 6.2 one call of TD(0) with 100 runs x 100 episodes. The bare lockstep
loop (draw A ~ pi, step) is timed too: it is the floor under every method.

Run from the repository root:

    python benchmarks/bench_td_prediction.py [--repeats R]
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
from rlbook.engine import learn as _learn  # noqa: E402


def bare_loop(mdp: rl.FiniteMDP, pi: np.ndarray) -> None:
    """The lockstep loop of 100 runs x 10 episodes with nothing learned."""
    setup = _learn.setup(mdp, episodes=10, runs=100, rng=0, gamma=None, max_steps=None)
    sim = setup.episodes_loop()
    while sim.running:
        sim.step(_learn.policy_actions(pi, sim.s, setup.rng))


def cases() -> dict:
    walk19 = rl.envs.make("random-walk", n=19, rewards=(-1.0, 1.0))
    walk5 = rl.envs.make("random-walk")
    pi19, pi5 = rl.policy.uniform(walk19), rl.policy.uniform(walk5)
    sweep = dict(episodes=10, runs=100, rng=0)
    batch = dict(
        episodes=100, runs=100, alpha=0.001, initial=np.where(walk5.terminal, 0, 0.5), rng=0
    )
    td = rl.td
    return {
        "bare loop, 19-state walk, 100 x 10": lambda: bare_loop(walk19, pi19),
        "Figure 7.2 n-step n=1, 100 x 10": lambda: td.n_step_prediction(
            walk19, pi19, n=1, alpha=0.4, **sweep
        ),
        "Figure 7.2 n-step n=8, 100 x 10": lambda: td.n_step_prediction(
            walk19, pi19, n=8, alpha=0.4, **sweep
        ),
        "Figure 7.2 n-step n=512, 100 x 10": lambda: td.n_step_prediction(
            walk19, pi19, n=512, alpha=0.4, **sweep
        ),
        "Figure 12.3 lambda-return 0.8, 100 x 10": lambda: td.lambda_return_prediction(
            walk19, pi19, lam=0.8, alpha=0.4, **sweep
        ),
        "Figure 12.6 TD(0.8) accumulating, 100 x 10": lambda: td.prediction(
            walk19, pi19, lam=0.8, alpha=0.4, **sweep
        ),
        "Figure 12.8 true online 0.8, 100 x 10": lambda: td.true_online_prediction(
            walk19, pi19, lam=0.8, alpha=0.4, **sweep
        ),
        "Example 6.2 TD(0), 100 x 100": lambda: td.prediction(
            walk5, pi5, episodes=100, runs=100, alpha=0.1, rng=0
        ),
        "Figure 6.2 batch TD(0), 100 x 100": lambda: td.batch_prediction(
            walk5, pi5, method="td", **batch
        ),
        "Figure 6.2 batch MC, 100 x 100": lambda: td.batch_prediction(
            walk5, pi5, method="mc", **batch
        ),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    for name, call in cases().items():
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            call()
            times.append(time.perf_counter() - start)
        print(f"{name:44s} {np.median(times) * 1e3:8.1f} ms  (best {min(times) * 1e3:.1f})")


if __name__ == "__main__":
    main()
