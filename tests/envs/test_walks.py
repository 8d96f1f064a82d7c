"""The random walk and the short corridor: true values solved here with numpy."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rlbook as rl
from rlbook.envs import ENVIRONMENTS
from rlbook.envs.walks import random_walk, short_corridor


def evaluate(mdp, pi):
    """v_pi from (I - gamma P_pi) v = r_pi over the non-terminal states (0 at terminals)."""
    P = np.einsum("sa,sat->st", pi, mdp.P)
    r = (pi * mdp.R).sum(axis=1)
    live = ~mdp.terminal
    v = np.zeros(mdp.n_states)
    v[live] = np.linalg.solve(np.eye(live.sum()) - mdp.gamma * P[np.ix_(live, live)], r[live])
    return v


def coin(mdp, p_right=0.5):
    """The policy that goes right with probability p_right in every state."""
    return np.tile([1.0 - p_right, p_right], (mdp.n_states, 1))


def successor(mdp, s, a):
    """The single next state and reward of a deterministic pair."""
    i = s * mdp.n_actions + mdp.action_labels.index(a)
    assert mdp.indptr[i + 1] - mdp.indptr[i] == 1
    k = mdp.indptr[i]
    return int(mdp.next_state[k]), float(mdp.reward[k])


# ---------------------------------------------------------------------- random walk
def test_random_walk_layout():
    mdp = rl.envs.make("random-walk")
    assert repr(mdp) == (
        "FiniteMDP('random-walk': 7 states (2 terminal), 2 actions, 14 outcomes, gamma=1)"
    )
    assert mdp.state_labels == tuple(range(7))
    assert mdp.action_labels == ("left", "right")
    assert mdp.terminal.tolist() == [True] + [False] * 5 + [True]
    assert mdp.initial.tolist() == [0, 0, 0, 1, 0, 0, 0]
    assert mdp.to_grid(np.arange(7.0)).tolist() == [list(range(7))]


def test_random_walk_dynamics():
    mdp = random_walk(n=4, rewards=(-2.0, 3.0))
    assert successor(mdp, 1, "left") == (0, -2.0)
    assert successor(mdp, 4, "right") == (5, 3.0)
    for s in range(1, 5):
        if s > 1:
            assert successor(mdp, s, "left") == (s - 1, 0.0)
        if s < 4:
            assert successor(mdp, s, "right") == (s + 1, 0.0)


@pytest.mark.parametrize(("n", "start"), [(1, 1), (4, 2), (5, 3), (6, 3), (19, 10)])
def test_random_walk_starts_in_the_middle(n, start):
    mdp = random_walk(n=n)
    assert mdp.n_states == n + 2
    assert int(np.argmax(mdp.initial)) == start and mdp.initial.max() == 1.0


def test_random_walk_true_values_example_6_2():
    mdp = random_walk()
    np.testing.assert_allclose(evaluate(mdp, coin(mdp)), np.arange(7) / 6 * [0, 1, 1, 1, 1, 1, 0])


def test_random_walk_true_values_example_7_1():
    mdp = random_walk(n=19, rewards=(-1.0, 1.0))
    v = evaluate(mdp, coin(mdp))
    np.testing.assert_allclose(v[1:-1], np.linspace(-0.9, 0.9, 19), atol=1e-12)
    assert v[0] == v[-1] == 0.0


def test_random_walk_discounted():
    mdp = rl.envs.make("random-walk", n=1, gamma=0.5)
    assert mdp.gamma == 0.5
    # From the single state either exit pays at once: v = 0.5 * 0 + 0.5 * 1.
    assert evaluate(mdp, coin(mdp))[1] == pytest.approx(0.5)


def test_random_walk_simulated_returns():
    mdp = random_walk()
    rng = np.random.default_rng(7)
    runs = 4000
    s = mdp.reset(rng, size=runs)
    G = np.zeros(runs)
    done = np.zeros(runs, bool)
    for _ in range(500):
        a = rng.integers(2, size=runs)
        s, r, terminated = mdp.step(s, a, rng)
        G += np.where(done, 0.0, r)
        done |= terminated
    assert done.all()
    assert G.mean() == pytest.approx(3 / 6, abs=0.04)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"n": 0}, ValueError, "n must be an integer >= 1"),
        ({"n": 2.5}, TypeError, "n must be an integer"),
        ({"rewards": (1.0,)}, ValueError, "rewards must be a pair"),
        ({"rewards": "ab"}, ValueError, "rewards must be a pair"),
        ({"rewards": (0.0, float("nan"))}, ValueError, "rewards[1]"),
        ({"gamma": 1.5}, ValueError, "gamma"),
    ],
)
def test_random_walk_rejects_bad_input(kwargs, error, message):
    with pytest.raises(error) as info:
        random_walk(**kwargs)
    assert message in str(info.value)


# ---------------------------------------------------------------------- short corridor
def test_short_corridor_switched_actions():
    mdp = rl.envs.make("short-corridor")
    assert mdp.state_labels == (0, 1, 2, 3) and mdp.action_labels == ("left", "right")
    assert mdp.terminal.tolist() == [False, False, False, True]
    assert mdp.initial.tolist() == [1, 0, 0, 0] and mdp.gamma == 1.0
    assert successor(mdp, 0, "left") == (0, -1.0)
    assert successor(mdp, 0, "right") == (1, -1.0)
    assert successor(mdp, 1, "right") == (0, -1.0)  # reversed
    assert successor(mdp, 1, "left") == (2, -1.0)  # reversed
    assert successor(mdp, 2, "left") == (1, -1.0)
    assert successor(mdp, 2, "right") == (3, -1.0)
    assert mdp.to_grid(np.arange(4.0)).shape == (1, 4)


def test_short_corridor_values_example_13_1():
    mdp = short_corridor()
    ps = np.linspace(0.01, 0.99, 981)
    v = np.array([evaluate(mdp, coin(mdp, p))[0] for p in ps])
    best = int(np.argmax(v))
    assert ps[best] == pytest.approx(0.59, abs=0.01)
    assert v[best] == pytest.approx(-11.6, abs=0.1)
    # The epsilon-greedy policies (epsilon = 0.1) of the book's figure.
    assert evaluate(mdp, coin(mdp, 0.95))[0] == pytest.approx(-44, abs=0.5)
    assert evaluate(mdp, coin(mdp, 0.05))[0] == pytest.approx(-82, abs=0.5)


# ---------------------------------------------------------------------- registry, gymnasium
WALK_ENVS = ["random-walk", "short-corridor"]


@pytest.mark.parametrize("name", WALK_ENVS)
def test_registered_builder(name):
    assert rl.envs.make(name).name == name
    assert "Example" in rl.envs.describe(name)


@pytest.mark.parametrize("name", WALK_ENVS)
def test_gymnasium_conformance(name):
    mdp = rl.envs.make(name)
    env = gym.make(ENVIRONMENTS[name][2])
    check_env(env.unwrapped, skip_render_check=True)
    assert rl.FiniteMDP.from_gymnasium(env, gamma=mdp.gamma) == mdp
