"""FiniteMDP <-> gymnasium: toy-text tables read through wrappers, and the env of an MDP.

Expected numbers are recomputed here from each environment's own ``P`` table.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.seeding import np_random

from rlbook.mdp import FiniteMDP

ENVS = [
    ("FrozenLake-v1", {}),
    ("FrozenLake-v1", {"is_slippery": False}),
    ("FrozenLake-v1", {"map_name": "8x8"}),
    ("CliffWalking-v1", {}),
    ("Taxi-v4", {}),
]
IDS = ["frozenlake", "frozenlake-dry", "frozenlake-8x8", "cliffwalking", "taxi"]


def expected_terminal(env_id: str, env) -> set[int]:
    u = env.unwrapped
    if env_id.startswith("FrozenLake"):
        return {int(s) for s in np.flatnonzero(np.isin(u.desc.ravel(), [b"H", b"G"]))}
    if env_id.startswith("CliffWalking"):
        return {47}
    # Taxi: passenger at its destination, with the taxi there too.
    found = set()
    for s in range(500):
        row, col, passenger, dest = u.decode(s)
        if passenger == dest and (row, col) == u.locs[dest]:
            found.add(s)
    return found


def table_arrays(table: dict, S: int, A: int) -> tuple[np.ndarray, np.ndarray]:
    """P (S, A, S) and r(s, a) summed straight from a toy-text table."""
    P = np.zeros((S, A, S))
    R = np.zeros((S, A))
    for s in range(S):
        for a in range(A):
            for p, s_next, r, _ in table[s][a]:
                P[s, a, s_next] += p
                R[s, a] += p * r
    return P, R


@pytest.fixture(scope="module", params=list(range(len(ENVS))), ids=IDS)
def case(request):
    env_id, kwargs = ENVS[request.param]
    env = gym.make(env_id, **kwargs)
    return env_id, env, FiniteMDP.from_gymnasium(env, gamma=0.95)


def test_reads_through_wrappers(case):
    _, env, mdp = case
    assert type(env) is not type(env.unwrapped)  # gym.make wrapped it
    assert (mdp.n_states, mdp.n_actions) == (env.observation_space.n, env.action_space.n)
    assert mdp.gamma == 0.95


def test_terminal_states(case):
    env_id, env, mdp = case
    assert set(np.flatnonzero(mdp.terminal).tolist()) == expected_terminal(env_id, env)
    sizes = {"FrozenLake-v1": None, "CliffWalking-v1": 1, "Taxi-v4": 4}
    if sizes[env_id] is not None:
        assert mdp.terminal.sum() == sizes[env_id]


def test_initial_is_the_start_distribution(case):
    _, env, mdp = case
    np.testing.assert_array_equal(mdp.initial, env.unwrapped.initial_state_distrib)


def test_dynamics_equal_the_table(case):
    _, env, mdp = case
    S, A = mdp.n_states, mdp.n_actions
    P, R = table_arrays(env.unwrapped.P, S, A)
    live = ~mdp.terminal
    np.testing.assert_allclose(mdp.P[live], P[live], atol=1e-12)
    np.testing.assert_allclose(mdp.R[live], R[live], atol=1e-12)
    np.testing.assert_allclose(mdp.P_sparse.toarray().reshape(S, A, S)[live], P[live], atol=1e-12)
    for s in np.flatnonzero(mdp.terminal):  # absorbing, zero reward
        assert (mdp.P[s, :, s] == 1.0).all() and (mdp.R[s] == 0.0).all()
    assert mdp.allowed.all()


def test_frozen_lake_specifics():
    mdp = FiniteMDP.from_gymnasium(gym.make("FrozenLake-v1"), gamma=1.0)
    assert mdp.terminal.sum() == 5 and mdp.terminal[[5, 7, 11, 12, 15]].all()
    assert mdp.action_labels == ("left", "down", "right", "up")
    assert mdp.grid_shape == (4, 4)
    assert mdp.state_index((1, 2)) == 6
    np.testing.assert_array_equal(mdp.to_grid(np.arange(16.0)), np.arange(16.0).reshape(4, 4))
    # Slippery: from state 0 going right, 1/3 each to 0 (slip up), 1 (right), 4 (slip down).
    np.testing.assert_allclose(mdp.P[0, 2, [0, 1, 4]], 1 / 3)
    assert mdp.R[14, 2] == pytest.approx(1 / 3)  # from 14, the goal 15 is one of three slips
    dry = FiniteMDP.from_gymnasium(gym.make("FrozenLake-v1", is_slippery=False), gamma=1.0)
    assert dry.deterministic and dry.R[14, 2] == 1.0
    big = FiniteMDP.from_gymnasium(gym.make("FrozenLake-v1", map_name="8x8"), gamma=1.0)
    assert (big.n_states, int(big.terminal.sum())) == (64, 11)


def test_cliff_walking_specifics():
    mdp = FiniteMDP.from_gymnasium(gym.make("CliffWalking-v1"), gamma=1.0)
    assert mdp.initial[36] == 1.0 and mdp.grid_shape == (4, 12)
    assert mdp.P[36, 1, 36] == 1.0 and mdp.R[36, 1] == -100.0  # right from start: the cliff
    assert mdp.P[35, 2, 47] == 1.0 and mdp.R[35, 2] == -1.0  # down into the goal


def test_inconsistent_tables_are_rejected():
    class Toy(gym.Env):
        observation_space = gym.spaces.Discrete(3)
        action_space = gym.spaces.Discrete(1)

        def __init__(self, done_from_1: bool):
            # 0 -> 1 -> 2, and 0 enters 2 with done=True: so 2 is terminal, entered from 1
            # (reachable from the start 0) with done=False unless done_from_1.
            self.P = {
                0: {0: [(0.5, 1, 0.0, False), (0.5, 2, 1.0, True)]},
                1: {0: [(1.0, 2, 1.0, done_from_1)]},
                2: {0: [(1.0, 2, 0.0, True)]},
            }
            self.initial_state_distrib = np.array([1.0, 0.0, 0.0])

    with pytest.raises(ValueError, match=r"inconsistent table: state 2 .* from state 1, action 0"):
        FiniteMDP.from_gymnasium(Toy(False), gamma=1.0)
    mdp = FiniteMDP.from_gymnasium(Toy(True), gamma=1.0)
    assert mdp.terminal.tolist() == [False, False, True]


def test_env_without_a_table_is_a_type_error():
    with pytest.raises(TypeError, match="CartPoleEnv has no toy-text transition table P"):
        FiniteMDP.from_gymnasium(gym.make("CartPole-v1"), gamma=1.0)


def check_quietly(env) -> None:
    """check_env, failing on any warning except the one about a missing registry spec."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    messages = [str(w.message) for w in caught if "spec" not in str(w.message)]
    assert messages == []


def test_to_gymnasium_round_trip(case):
    _, _, mdp = case
    env = mdp.to_gymnasium()
    check_quietly(env)
    back = FiniteMDP.from_gymnasium(env, gamma=mdp.gamma)
    assert back == mdp
    assert back.state_labels == mdp.state_labels and back.grid_shape == mdp.grid_shape
    assert back.action_labels == mdp.action_labels


def small_mdp() -> FiniteMDP:
    """Two actions, one of them outside A(0), Gaussian reward noise, and labels."""
    return FiniteMDP.from_outcomes(
        3,
        2,
        [0, 2, 2, 3, 4, 5, 6],
        [1, 2, 2, 2, 2, 2],
        [0.25, 0.75, 1.0, 1.0, 1.0, 1.0],
        [1.0, -1.0, 5.0, 6.0, 0.0, 0.0],
        gamma=0.5,
        terminal=[False, False, True],
        reward_std=[0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
        state_labels=["a", "b", "end"],
        action_labels=["go", "jump"],
        name="small",
    )


def test_round_trip_keeps_allowed_and_reward_noise():
    mdp = small_mdp()
    env = mdp.to_gymnasium(render_mode="ansi")
    check_quietly(env)
    assert env.P[0][1] == []  # outside A(0)
    assert env.P[0][0] == [(0.25, 1, 1.0, False), (0.75, 2, -1.0, True)]
    back = FiniteMDP.from_gymnasium(env, gamma=0.5)
    assert back == mdp
    np.testing.assert_array_equal(back.reward_std, mdp.reward_std)
    assert back.allowed.tolist() == [[True, False], [True, True], [True, True]]
    assert back.name == "small" and back.state_labels == ("a", "b", "end")
    assert FiniteMDP.from_gymnasium(gym.make("Taxi-v4"), gamma=1.0).name == "TaxiEnv"


def test_env_follows_the_mdp():
    mdp = FiniteMDP.from_gymnasium(gym.make("FrozenLake-v1"), gamma=1.0)
    env = mdp.to_gymnasium()
    rng = np.random.default_rng(0)
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        twin, _ = np_random(seed)  # the generator gymnasium seeds the env with
        assert obs == int(mdp.reset(twin))
        assert info["action_mask"].tolist() == [1, 1, 1, 1]
        for _ in range(30):
            a = int(rng.integers(4))
            s_next, r, terminated = mdp.step(obs, a, twin)
            obs, reward, term, trunc, _ = env.step(a)
            assert (obs, reward, term, trunc) == (int(s_next), float(r), bool(terminated), False)
            if term:
                break


def test_env_transitions_are_the_mdp_frequencies():
    # Slippery FrozenLake from state 0 going down: 1/3 each to 0 (left slip), 4, 1 (right slip).
    env = FiniteMDP.from_gymnasium(gym.make("FrozenLake-v1"), gamma=1.0).to_gymnasium()
    env.reset(seed=1)
    counts = {0: 0, 1: 0, 4: 0}
    n = 3000
    for _ in range(n):
        env.unwrapped.s = 0
        obs, *_ = env.step(1)
        counts[obs] += 1
    sd = np.sqrt(n * (1 / 3) * (2 / 3))
    assert all(abs(c - n / 3) < 5 * sd for c in counts.values()), counts


def test_env_disallowed_action_is_a_no_op():
    env = small_mdp().to_gymnasium(render_mode="ansi")
    obs, info = env.reset(seed=0)
    env.s = 0
    obs, reward, terminated, truncated, info = env.step(1)
    assert (obs, reward, terminated, truncated) == (0, 0.0, False, False)
    assert info["action_mask"].tolist() == [1, 0]
    obs, reward, terminated, truncated, info = env.step(0)  # allowed: to b (noisy) or to end
    assert (obs, terminated) in {(1, False), (2, True)}
    assert obs == 1 or reward == -1.0
    env.s = 1
    assert env.render() == "state 'b'\n"
    assert small_mdp().to_gymnasium().render() is None
    with pytest.raises(ValueError, match="render_mode must be None or 'ansi'"):
        small_mdp().to_gymnasium(render_mode="human")
