"""Grid worlds: the book's numbers, computed here independently of rlbook's DP."""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rlbook as rl
from rlbook.envs import ENVIRONMENTS
from rlbook.envs.grid import cliff_walking, from_ascii, gridworld, gridworld_5x5, windy_gridworld


# ---------------------------------------------------------------------- independent solvers
def evaluate(mdp, pi):
    """v_pi from the linear system (I - gamma P_pi) v = r_pi over the non-terminal states."""
    P = np.einsum("sa,sat->st", pi, mdp.P)
    r = (pi * mdp.R).sum(axis=1)
    live = ~mdp.terminal
    v = np.zeros(mdp.n_states)
    v[live] = np.linalg.solve(np.eye(live.sum()) - mdp.gamma * P[np.ix_(live, live)], r[live])
    return v


def optimal_values(mdp, tol=1e-12):
    """A tiny value iteration: v <- max_a r(s, a) + gamma sum_s' p(s' | s, a) v(s')."""
    v = np.zeros(mdp.n_states)
    for _ in range(10_000):
        new = (mdp.R + mdp.gamma * mdp.P @ v).max(axis=1)
        if np.max(np.abs(new - v)) < tol:
            return new
        v = new
    raise AssertionError("value iteration did not converge")


def shortest_path(mdp, start, goal):
    """Breadth-first search over the transition graph: fewest steps from start to goal."""
    s0, g = mdp.state_index(start), mdp.state_index(goal)
    reach = mdp.P.sum(axis=1) > 0
    dist = {s0: 0}
    frontier = [s0]
    while frontier:
        nxt = []
        for s in frontier:
            for t in np.flatnonzero(reach[s]):
                if t not in dist:
                    dist[int(t)] = dist[s] + 1
                    nxt.append(int(t))
        frontier = nxt
    return dist[g]


def outcomes(mdp, cell, action):
    """{next cell: (probability, reward)} of one state-action pair, read off the flat arrays."""
    i = mdp.state_index(cell) * mdp.n_actions + mdp.action_labels.index(action)
    ks = range(mdp.indptr[i], mdp.indptr[i + 1])
    return {
        mdp.state_labels[mdp.next_state[k]]: (float(mdp.prob[k]), float(mdp.reward[k])) for k in ks
    }


def uniform(mdp):
    return np.full((mdp.n_states, mdp.n_actions), 1.0 / mdp.n_actions)


# ---------------------------------------------------------------------- Example 4.1
def test_gridworld_repr_labels_and_layout():
    mdp = rl.envs.make("gridworld")
    assert repr(mdp) == (
        "FiniteMDP('gridworld': 16 states (2 terminal), 4 actions, 64 outcomes, gamma=1)"
    )
    assert mdp.action_labels == ("up", "right", "down", "left")
    assert mdp.state_labels == tuple((i, j) for i in range(4) for j in range(4))
    assert [mdp.state_labels[s] for s in np.flatnonzero(mdp.terminal)] == [(0, 0), (3, 3)]
    np.testing.assert_allclose(mdp.initial, np.where(mdp.terminal, 0.0, 1.0 / 14))
    assert mdp.to_grid(np.arange(16.0)).tolist() == np.arange(16.0).reshape(4, 4).tolist()
    assert outcomes(mdp, (1, 2), "up") == {(0, 2): (1.0, -1.0)}
    assert outcomes(mdp, (1, 0), "left") == {(1, 0): (1.0, -1.0)}
    assert outcomes(mdp, (0, 1), "left") == {(0, 0): (1.0, -1.0)}


def test_gridworld_random_policy_values_figure_4_1():
    mdp = gridworld()
    v = mdp.to_grid(evaluate(mdp, uniform(mdp)))
    expected = [[0, -14, -20, -22], [-14, -18, -20, -20], [-20, -20, -18, -14], [-22, -20, -14, 0]]
    np.testing.assert_allclose(v, expected, atol=1e-9)


# ---------------------------------------------------------------------- Example 3.5
def test_gridworld_5x5_dynamics():
    mdp = rl.envs.make("gridworld-5x5")
    assert mdp.n_states == 25 and not mdp.terminal.any() and mdp.gamma == 0.9
    np.testing.assert_allclose(mdp.initial, 1 / 25)
    for a in mdp.action_labels:
        assert outcomes(mdp, (0, 1), a) == {(4, 1): (1.0, 10.0)}
        assert outcomes(mdp, (0, 3), a) == {(2, 3): (1.0, 5.0)}
    assert outcomes(mdp, (0, 0), "up") == {(0, 0): (1.0, -1.0)}
    assert outcomes(mdp, (4, 4), "right") == {(4, 4): (1.0, -1.0)}
    assert outcomes(mdp, (2, 2), "down") == {(3, 2): (1.0, 0.0)}
    assert rl.envs.make("gridworld-5x5", gamma=0.5).gamma == 0.5


def test_gridworld_5x5_values_figures_3_2_and_3_5():
    mdp = gridworld_5x5()
    random_policy = [
        [3.3, 8.8, 4.4, 5.3, 1.5],
        [1.5, 3.0, 2.3, 1.9, 0.5],
        [0.1, 0.7, 0.7, 0.4, -0.4],
        [-1.0, -0.4, -0.4, -0.6, -1.2],
        [-1.9, -1.3, -1.2, -1.4, -2.0],
    ]
    np.testing.assert_allclose(mdp.to_grid(evaluate(mdp, uniform(mdp))), random_policy, atol=0.05)
    optimal = [
        [22.0, 24.4, 22.0, 19.4, 17.5],
        [19.8, 22.0, 19.8, 17.8, 16.0],
        [17.8, 19.8, 17.8, 16.0, 14.4],
        [16.0, 17.8, 16.0, 14.4, 13.0],
        [14.4, 16.0, 14.4, 13.0, 11.7],
    ]
    np.testing.assert_allclose(mdp.to_grid(optimal_values(mdp)), optimal, atol=0.05)


# ---------------------------------------------------------------------- Example 6.5
def test_windy_gridworld_layout_and_wind_of_the_column_left():
    mdp = windy_gridworld()
    assert (mdp.n_states, mdp.n_actions, mdp.name) == (70, 4, "windy-gridworld")
    assert mdp.initial[mdp.state_index((3, 0))] == 1.0
    assert [mdp.state_labels[s] for s in np.flatnonzero(mdp.terminal)] == [(3, 7)]
    assert mdp.deterministic
    assert outcomes(mdp, (3, 2), "right") == {(3, 3): (1.0, -1.0)}  # column 2: no wind
    assert outcomes(mdp, (3, 3), "right") == {(2, 4): (1.0, -1.0)}  # column 3: wind 1
    assert outcomes(mdp, (3, 6), "left") == {(1, 5): (1.0, -1.0)}  # column 6: wind 2
    assert outcomes(mdp, (4, 7), "down") == {(3, 7): (1.0, -1.0)}  # down 1, up 2
    assert outcomes(mdp, (0, 6), "up") == {(0, 6): (1.0, -1.0)}  # clipped at the top


@pytest.mark.parametrize(
    ("options", "steps"),
    [({}, 15), ({"king_moves": True}, 7), ({"king_moves": True, "stay_action": True}, 7)],
)
def test_windy_gridworld_shortest_paths(options, steps):
    mdp = rl.envs.make("windy-gridworld", **options)
    assert shortest_path(mdp, (3, 0), (3, 7)) == steps
    # With -1 per step and gamma = 1 the optimal value of the start is minus the path length.
    v = optimal_values(mdp)
    assert v[mdp.state_index((3, 0))] == pytest.approx(-steps)


def test_windy_gridworld_action_labels():
    assert windy_gridworld(king_moves=True).action_labels == (
        "N",
        "NE",
        "E",
        "SE",
        "S",
        "SW",
        "W",
        "NW",
    )
    assert windy_gridworld(king_moves=True, stay_action=True).action_labels[-1] == "stay"
    assert windy_gridworld(stay_action=True).action_labels == (
        "up",
        "right",
        "down",
        "left",
        "stay",
    )
    mdp = windy_gridworld(king_moves=True, stay_action=True)
    assert outcomes(mdp, (3, 7 - 1), "stay") == {(1, 6): (1.0, -1.0)}  # the wind still blows
    assert outcomes(mdp, (0, 0), "NW") == {(0, 0): (1.0, -1.0)}
    assert outcomes(mdp, (0, 2), "NE") == {(0, 3): (1.0, -1.0)}  # slides along the edge


def test_stochastic_wind_thirds():
    mdp = windy_gridworld(stochastic_wind=True)
    third = pytest.approx(1 / 3)
    got = outcomes(mdp, (3, 6), "right")  # wind 2: pushed up 2, 3 or 1
    assert set(got) == {(1, 7), (0, 7), (2, 7)}
    assert all(p == third for p, _ in got.values())
    got = outcomes(mdp, (2, 6), "right")  # pushes 3 and 2 both end at the top row
    assert set(got) == {(0, 7), (1, 7)}
    assert got[(0, 7)][0] == pytest.approx(2 / 3) and got[(1, 7)][0] == third
    assert outcomes(mdp, (3, 1), "right") == {(3, 2): (1.0, -1.0)}  # no wind: deterministic
    got = outcomes(mdp, (3, 8), "left")  # wind 1: pushed up 1, 2 or 0
    assert set(got) == {(2, 7), (1, 7), (3, 7)}


def test_stochastic_wind_simulated_frequencies():
    mdp = windy_gridworld(stochastic_wind=True)
    n = 30_000
    s = np.full(n, mdp.state_index((3, 6)))
    s_next, r, terminated = mdp.step(s, np.ones(n, int), rng=np.random.default_rng(1))
    assert np.all(r == -1.0) and not terminated.any()
    freq = np.bincount(s_next, minlength=mdp.n_states) / n
    for cell in [(1, 7), (0, 7), (2, 7)]:
        assert freq[mdp.state_index(cell)] == pytest.approx(1 / 3, abs=0.015)
    assert freq.sum() == pytest.approx(1.0)


# ---------------------------------------------------------------------- Example 6.6
def test_cliff_walking_layout_and_cliff():
    mdp = rl.envs.make("cliff-walking")
    assert mdp.n_states == 48 - 10
    grid = mdp.to_grid(np.zeros(mdp.n_states))
    assert np.isnan(grid[3, 1:11]).all() and not np.isnan(grid[:3]).any()
    assert outcomes(mdp, (3, 0), "right") == {(3, 0): (1.0, -100.0)}
    assert outcomes(mdp, (2, 5), "down") == {(3, 0): (1.0, -100.0)}
    assert outcomes(mdp, (2, 11), "down") == {(3, 11): (1.0, -1.0)}
    assert outcomes(mdp, (3, 0), "up") == {(2, 0): (1.0, -1.0)}


def test_cliff_walking_optimal_return_and_path():
    mdp = cliff_walking()
    v = optimal_values(mdp)
    assert v[mdp.state_index((3, 0))] == pytest.approx(-13)
    q = mdp.R + mdp.P @ v
    s, path = mdp.state_index((3, 0)), []
    while not mdp.terminal[s]:
        path.append(mdp.state_labels[s])
        s = int(mdp.step(s, int(np.argmax(q[s])))[0])
    assert path == [(3, 0)] + [(2, j) for j in range(12)]


def test_cliff_walking_simulated_safe_path():
    mdp = cliff_walking()
    actions = ["up"] + ["right"] * 11 + ["down"]
    s, total = mdp.reset(rng=0, size=3), np.zeros(3)
    for name in actions:
        s, r, terminated = mdp.step(s, np.full(3, mdp.action_labels.index(name)), rng=0)
        total += r
    assert terminated.all() and total.tolist() == [-13.0] * 3


def test_cliff_walking_matches_gymnasium():
    env = gym.make("CliffWalking-v1").unwrapped
    mdp = cliff_walking()
    for s, label in enumerate(mdp.state_labels):
        if mdp.terminal[s]:
            continue
        for a in range(4):  # same action order: up, right, down, left
            [(p, s2, r, _)] = env.P[label[0] * 12 + label[1]][a]
            assert outcomes(mdp, label, mdp.action_labels[a]) == {divmod(s2, 12): (p, r)}


# ---------------------------------------------------------------------- from_ascii
def test_from_ascii_matches_frozen_lake():
    env = gym.make("FrozenLake-v1", is_slippery=False).unwrapped
    rows = ["".join(c.decode() for c in row).replace("F", ".") for row in env.desc]
    mdp = from_ascii(rows, step_reward=0.0, rewards={"G": 1.0})
    assert [mdp.state_labels[s] for s in np.flatnonzero(mdp.terminal)] == [
        divmod(s, 4) for s in range(16) if env.desc.ravel()[s] in b"GH"
    ]
    np.testing.assert_allclose(mdp.initial, env.initial_state_distrib)
    ours = {0: "left", 1: "down", 2: "right", 3: "up"}  # gymnasium's action order
    for s, label in enumerate(mdp.state_labels):
        if mdp.terminal[s]:
            continue
        for a, name in ours.items():
            [(p, s2, r, _)] = env.P[s][a]
            assert outcomes(mdp, label, name) == {divmod(s2, 4): (p, r)}


def test_from_ascii_walls_and_layout():
    mdp = from_ascii(
        """
        S.#
        #..
        ..G
        """
    )
    assert mdp.n_states == 7 and (0, 2) not in mdp.state_labels
    grid = mdp.to_grid(np.ones(mdp.n_states))
    assert np.isnan(grid[0, 2]) and np.isnan(grid[1, 0]) and np.nansum(grid) == 7
    assert outcomes(mdp, (0, 1), "right") == {(0, 1): (1.0, -1.0)}  # into the wall
    assert outcomes(mdp, (0, 0), "down") == {(0, 0): (1.0, -1.0)}  # into the wall
    assert outcomes(mdp, (0, 1), "down") == {(1, 1): (1.0, -1.0)}
    assert shortest_path(mdp, (0, 0), (2, 2)) == 4
    np.testing.assert_allclose(mdp.initial, np.eye(7)[0])


def test_from_ascii_holes_rewards_and_no_start():
    mdp = from_ascii(
        ["..H", "..G"], step_reward=0.0, rewards={"G": 1.0, "H": -5.0, (1, 0): 3.0, (1, 2): 2.0}
    )
    assert mdp.terminal.tolist() == [False, False, True, False, False, True]
    np.testing.assert_allclose(mdp.initial, np.where(mdp.terminal, 0, 0.25))
    assert outcomes(mdp, (0, 1), "right") == {(0, 2): (1.0, -5.0)}
    assert outcomes(mdp, (1, 1), "right") == {(1, 2): (1.0, 2.0)}  # the cell beats its symbol
    assert outcomes(mdp, (0, 0), "down") == {(1, 0): (1.0, 3.0)}
    assert outcomes(mdp, (1, 0), "left") == {(1, 0): (1.0, 3.0)}  # ends in (1, 0) again
    assert outcomes(mdp, (0, 0), "right") == {(0, 1): (1.0, 0.0)}


def test_from_ascii_bump_reward_and_stay():
    mdp = from_ascii(["..", ".#"], step_reward=0.0, bump_reward=-1.0, stay_action=True)
    assert outcomes(mdp, (0, 0), "up") == {(0, 0): (1.0, -1.0)}
    assert outcomes(mdp, (0, 1), "down") == {(0, 1): (1.0, -1.0)}  # into the wall
    assert outcomes(mdp, (0, 0), "stay") == {(0, 0): (1.0, 0.0)}  # not a bump
    assert outcomes(mdp, (0, 0), "right") == {(0, 1): (1.0, 0.0)}


def test_from_ascii_cliff_returns_to_any_start():
    mdp = from_ascii(["S...", "SCCG"], rewards={"C": -50.0, (1, 2): -70.0})
    assert mdp.initial[mdp.state_index((0, 0))] == 0.5
    assert outcomes(mdp, (0, 1), "down") == {(0, 0): (0.5, -50.0), (1, 0): (0.5, -50.0)}
    assert outcomes(mdp, (0, 2), "down") == {(0, 0): (0.5, -70.0), (1, 0): (0.5, -70.0)}
    assert outcomes(mdp, (1, 0), "right") == {(0, 0): (0.5, -50.0), (1, 0): (0.5, -50.0)}


def test_from_ascii_teleports():
    jumps = {(1, 1): ((2, 2), 7.0), (0, 1): ((1, 0), -2.0)}
    mdp = from_ascii(["S.#", "...", "..G"], step_reward=0.0, teleports=jumps)
    for a in mdp.action_labels:
        assert outcomes(mdp, (1, 1), a) == {(2, 2): (1.0, 7.0)}
        assert outcomes(mdp, (0, 1), a) == {(1, 0): (1.0, -2.0)}
    assert outcomes(mdp, (1, 0), "right") == {(1, 1): (1.0, 0.0)}


def assert_outcomes(got, expected):
    assert set(got) == set(expected)
    for cell, (p, r) in expected.items():
        assert got[cell] == (pytest.approx(p), pytest.approx(r))


def test_from_ascii_slip():
    mdp = from_ascii([".....", "..S..", "....."], slip=0.4, step_reward=0.0)
    # 0.6 as chosen, 0.4 spread over the four moves (the chosen one included)
    expected = {(0, 2): (0.7, 0.0), (1, 3): (0.1, 0.0), (2, 2): (0.1, 0.0), (1, 1): (0.1, 0.0)}
    assert_outcomes(outcomes(mdp, (1, 2), "up"), expected)
    expected = {(0, 0): (0.8, 0.0), (0, 1): (0.1, 0.0), (1, 0): (0.1, 0.0)}  # up, left bump
    assert_outcomes(outcomes(mdp, (0, 0), "up"), expected)


def test_from_ascii_wind_with_walls():
    mdp = from_ascii(["#..", "...", "S.."], wind=[0, 1, 0])
    assert outcomes(mdp, (2, 1), "left") == {(1, 0): (1.0, -1.0)}  # wind of column 1
    assert outcomes(mdp, (1, 1), "left") == {(1, 1): (1.0, -1.0)}  # blown into the wall
    assert outcomes(mdp, (2, 1), "up") == {(0, 1): (1.0, -1.0)}


def test_from_ascii_gymnasium_round_trip():
    mdp = from_ascii(["S..", ".CH", "..G"], slip=0.2, gamma=0.95)
    assert rl.FiniteMDP.from_gymnasium(mdp.to_gymnasium(), gamma=0.95) == mdp


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"map": "S.x\n..G"}, "row 0, column 2: unknown symbol 'x'"),
        ({"map": "S.g\n..G"}, "did you mean 'G'"),
        ({"map": ["S..", "..", "..G"]}, "row 1 has 2"),
        ({"map": "\n\n"}, "empty"),
        ({"map": "##\n##"}, "no state"),
        ({"map": "..\nCG"}, "no start"),
        ({"map": "S..\n..G", "wind": [0, 1]}, "3 columns, got 2"),
        ({"map": "S..\n..G", "wind": [0, 0.5, 1]}, "integers"),
        ({"map": "S.#\n..G", "teleports": {(0, 0): ((0, 2), 1.0)}}, "(0, 2), which is a wall"),
        ({"map": "SC.\n..G", "teleports": {(0, 0): ((0, 1), 1.0)}}, "cliff"),
        ({"map": "S..\n..G", "teleports": {(1, 2): ((0, 0), 1.0)}}, "terminal"),
        ({"map": "S..\n..G", "teleports": {(5, 0): ((0, 0), 1.0)}}, "outside the 2 x 3 map"),
        ({"map": "S..\n..G", "teleports": {(0, 1): (0, 0)}}, "((row, col), reward)"),
        ({"map": "S..\n..G", "rewards": {"#": 1.0}}, "bump_reward"),
        ({"map": "S..\n..G", "rewards": {"g": 1.0}}, "did you mean 'G'"),
        ({"map": "S..\n..G", "rewards": {(2, 0): 1.0}}, "outside"),
        ({"map": "S..\n..G", "slip": 1.5}, "slip"),
        ({"map": "S..\n..G", "gamma": 1.5}, "gamma"),
    ],
)
def test_from_ascii_rejects_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        from_ascii(**kwargs)


def test_from_ascii_rejects_wrong_types():
    with pytest.raises(TypeError, match="map must be"):
        from_ascii(42)
    with pytest.raises(TypeError, match="step_reward"):
        from_ascii("S.G", step_reward="-1")


# ---------------------------------------------------------------------- registry, gymnasium
GRID_ENVS = ["gridworld", "gridworld-5x5", "windy-gridworld", "cliff-walking"]


@pytest.mark.parametrize("name", GRID_ENVS)
def test_registered_builder(name):
    mdp = rl.envs.make(name)
    assert mdp.name == name
    assert "Example" in rl.envs.describe(name)


@pytest.mark.parametrize("name", GRID_ENVS)
def test_gymnasium_conformance(name):
    mdp = rl.envs.make(name)
    env = gym.make(ENVIRONMENTS[name][2])
    check_env(env.unwrapped, skip_render_check=True)
    assert rl.FiniteMDP.from_gymnasium(env, gamma=mdp.gamma) == mdp
