"""Environment steps per second of rlbook's TD control methods, against a gymnasium loop.

Each method learns cliff walking (Example 6.6; epsilon = 0.1, alpha = 0.5) in ``--runs``
independent runs of ``--episodes`` episodes, all in lockstep. The figure of merit is the
number of environment steps taken, summed over runs (``result.lengths.sum()``), per second.
The reference ("x gym") is a bare single-run Python loop through gymnasium's
``CliffWalking-v1`` with random actions; the time of one run of tabular Q-learning written
as a plain Python loop over it, with a numpy Q table, is printed too.

Times are CPU seconds of this process (``time.process_time``), the best of ``--repeats``,
so that other work on a shared host counts less; wall-clock seconds are printed beside them.

Run from the repository root:

    python benchmarks/bench_td_control.py [--runs 1000] [--episodes 500] [--repeats 3]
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

METHODS = {
    "q_learning": {},
    "expected_sarsa": {},
    "double_q_learning": {},
    "sarsa": {},
    "sarsa(lam=0.9)": {"lam": 0.9},
    "n_step_sarsa(n=4)": {"n": 4},
    "q_lambda(lam=0.9)": {"lam": 0.9},
}
# actor_critic is left out: on the cliff its softmax actor walks for very long episodes
# (minutes for 1000 runs x 500 episodes), which measures the task rather than the loop.


def timed(function, repeats: int) -> tuple[float, float, object]:
    """Best CPU and wall seconds of ``repeats`` calls, and the last result."""
    best_cpu = best_wall = float("inf")
    for _ in range(repeats):
        cpu, wall = time.process_time(), time.perf_counter()
        result = function()
        best_cpu = min(best_cpu, time.process_time() - cpu)
        best_wall = min(best_wall, time.perf_counter() - wall)
    return best_cpu, best_wall, result


def gymnasium_steps(steps: int, seed: int) -> int:
    """A bare single-run loop through gymnasium's CliffWalking-v1 with random actions."""
    import gymnasium as gym

    env = gym.make("CliffWalking-v1")
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    for a in rng.integers(4, size=steps):
        _, _, terminated, truncated, _ = env.step(int(a))
        if terminated or truncated:
            env.reset()
    return steps


def gymnasium_q_learning(episodes: int, seed: int) -> int:
    """Single-run Q-learning through gymnasium's CliffWalking-v1; returns the steps taken."""
    import gymnasium as gym

    env = gym.make("CliffWalking-v1")
    rng = np.random.default_rng(seed)
    Q = np.zeros((env.observation_space.n, env.action_space.n))
    steps = 0
    for episode in range(episodes):
        s, _ = env.reset(seed=seed + episode)
        done = False
        while not done:
            if rng.random() < 0.1:
                a = int(rng.integers(4))
            else:
                q = Q[s]
                a = int(rng.choice(np.flatnonzero(q == q.max())))
            s_next, r, terminated, truncated, _ = env.step(a)
            target = r + (0.0 if terminated else Q[s_next].max())
            Q[s, a] += 0.5 * (target - Q[s, a])
            s, done, steps = s_next, terminated or truncated, steps + 1
    return steps


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", nargs="*", help="method names to time (all by default)")
    args = parser.parse_args(argv)
    mdp = rl.envs.make("cliff-walking")

    cpu, wall, steps = timed(lambda: gymnasium_steps(200_000, 0), 1)
    reference = steps / cpu
    print(f"gymnasium CliffWalking-v1, one run, random actions: {reference / 1e3:6.0f} k steps/s")
    cpu, wall, steps = timed(lambda: gymnasium_q_learning(100, 0), 1)
    student = steps / cpu
    print(f"gymnasium CliffWalking-v1, one run, Q-learning:     {student / 1e3:6.0f} k steps/s")
    print("x gym: against the random-action loop; x loop: against the Q-learning loop")
    print(
        f"{'method':20s} {'steps':>11s} {'CPU s':>7s} {'wall s':>7s} {'M steps/s':>10s} "
        f"{'x gym':>6s} {'x loop':>6s}"
    )
    for name, options in METHODS.items():
        if args.only and name not in args.only:
            continue
        method = getattr(rl.td, name.split("(")[0])
        kwargs = {"alpha": 0.5, "epsilon": 0.1} if name != "actor_critic" else {"alpha": 0.5}

        def run(method=method, kwargs=kwargs, options=options):
            return method(mdp, episodes=args.episodes, runs=args.runs, rng=0, **kwargs, **options)

        cpu, wall, result = timed(run, args.repeats)
        total = int(result.lengths.sum())
        rate = total / cpu
        print(
            f"{name:20s} {total:11d} {cpu:7.2f} {wall:7.2f} {rate / 1e6:10.2f} "
            f"{rate / reference:6.0f} {rate / student:6.0f}"
        )


if __name__ == "__main__":
    main()
