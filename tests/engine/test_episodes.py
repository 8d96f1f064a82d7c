"""The lockstep episode loop, the gymnasium adapter, and the maximization-bias MDP."""

import gymnasium as gym
import numpy as np
import pytest

import rlbook as rl
from rlbook._typing import ContinuousSimulator, DiscreteSimulator, Step
from rlbook.engine.episodes import Episodes, simulator
from rlbook.interop.gymnasium import GymBox, GymDiscrete


def play(env, policy_fn, *, episodes, runs, max_steps=None, seed=0):
    sim = Episodes(
        env, episodes=episodes, runs=runs, max_steps=max_steps, rng=np.random.default_rng(seed)
    )
    seen = []
    a = policy_fn(sim.s)
    while sim.running:
        t = sim.step(a)
        seen.append(t)
        a = policy_fn(sim.s)
    return sim, seen


def test_every_run_plays_its_episodes_and_records_returns():
    mdp = rl.envs.make("random-walk")  # start in 3, 'right' reaches 6 in three steps, reward 1
    right = mdp.action_labels.index("right")
    sim, _ = play(mdp, lambda s: np.full(s.shape, right), episodes=4, runs=5)
    assert np.all(sim.lengths == 3) and np.all(sim.returns == 1.0)
    assert sim.steps == 12 and not sim.truncated.any()
    assert np.all(sim.episode == 4)


def test_runs_advance_independently_and_cost_the_longest_run():
    mdp = rl.envs.make("random-walk", n=19)
    rng = np.random.default_rng(1)
    sim, seen = play(mdp, lambda s: rng.integers(2, size=s.shape), episodes=20, runs=50)
    totals = sim.lengths.sum(axis=1)
    assert len(np.unique(totals)) > 10  # the runs' episodes differ in length...
    assert sim.steps == totals.max()  # ...and the loop lasts as long as the longest run
    # Steps are recorded against the episode they belong to, in order within each run.
    for t in seen:
        live = t.active
        assert np.all(t.t[live] < sim.lengths[live, t.episode[live]])
    # the reward of a transition is 1 exactly when it enters the right end
    for t in seen:
        np.testing.assert_array_equal(t.r, (t.s_next == 20).astype(float))


def test_return_and_length_of_each_episode_match_its_steps():
    mdp = rl.envs.make("cliff-walking")
    rng = np.random.default_rng(2)
    sim, seen = play(
        mdp, lambda s: rng.integers(4, size=s.shape), episodes=3, runs=4, max_steps=300
    )
    totals = np.zeros((4, 3))
    counts = np.zeros((4, 3), int)
    for t in seen:
        live = np.flatnonzero(t.active)
        np.add.at(totals, (live, t.episode[live]), t.r[live])
        np.add.at(counts, (live, t.episode[live]), 1)
    np.testing.assert_allclose(totals, sim.returns)
    np.testing.assert_array_equal(counts, sim.lengths)


def test_max_steps_truncates_a_policy_that_never_terminates():
    mdp = rl.envs.make("gridworld")
    up = mdp.action_labels.index("up")
    sim, seen = play(mdp, lambda s: np.full(s.shape, up), episodes=3, runs=6, max_steps=25)
    # from the top row 'up' bumps forever, so those episodes are cut at 25 steps
    assert sim.lengths.max() == 25
    assert np.all(sim.truncated == (sim.lengths == 25))
    assert sim.truncated.any() and not sim.truncated.all()
    # a truncated step is done but not terminated: TD targets still bootstrap from it
    cut = [t for t in seen if np.any(t.done & ~t.terminated)]
    assert cut


def test_same_seed_same_episodes_bit_for_bit():
    mdp = rl.envs.make("windy-gridworld", stochastic_wind=True, king_moves=True)

    def once(seed):
        rng = np.random.default_rng(seed + 100)
        sim, _ = play(
            mdp,
            lambda s: rng.integers(8, size=s.shape),
            episodes=5,
            runs=7,
            max_steps=400,
            seed=seed,
        )
        return sim.lengths, sim.returns

    assert all(np.array_equal(x, y) for x, y in zip(once(3), once(3), strict=True))
    assert not np.array_equal(once(3)[0], once(4)[0])


def test_gymnasium_copies_play_like_the_finite_mdp():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    batch = simulator(env)
    assert isinstance(batch, GymDiscrete) and batch.n_states == 16
    right, down = 2, 1  # FrozenLake's action order: left, down, right, up

    def path(s):  # right, right, down, down, down, right reaches the goal avoiding holes
        plan = {0: right, 1: right, 2: down, 6: down, 10: down, 14: right}
        return np.array([plan.get(int(x), down) for x in s])

    sim, _ = play(batch, path, episodes=3, runs=4)
    assert np.all(sim.lengths == 6) and np.all(sim.returns == 1.0)
    mdp = rl.FiniteMDP.from_gymnasium(env, gamma=1.0)
    sim2, _ = play(mdp, path, episodes=3, runs=4)
    np.testing.assert_array_equal(sim.lengths, sim2.lengths)


def test_gymnasium_time_limit_ends_episodes_as_truncations():
    env = gym.make("FrozenLake-v1", is_slippery=False, max_episode_steps=5)
    left = 0  # stays in the corner forever
    sim, _ = play(simulator(env), lambda s: np.full(s.shape, left), episodes=2, runs=3)
    assert np.all(sim.lengths == 5) and sim.truncated.all()


class Drift:
    """A toy continuous-state simulator: x' = x + 0.1 a - 0.05 + noise, ends at x >= 1."""

    n_actions = 2
    low, high = np.array([-np.inf]), np.array([1.0])

    def reset(self, rng=None, size=None):
        rng = np.random.default_rng(rng)
        return rng.uniform(0.0, 0.5, size=(size or 1, 1))

    def step(self, s, a, rng=None):
        rng = np.random.default_rng(rng)
        x = s + (0.1 * np.asarray(a) - 0.05)[:, None] + 0.01 * rng.standard_normal(s.shape)
        terminated = x[:, 0] >= 1.0
        return Step(x, np.full(len(x), -1.0), terminated)


def test_a_continuous_state_simulator_runs_through_the_same_loop():
    env = Drift()
    assert isinstance(env, ContinuousSimulator) and not isinstance(env, DiscreteSimulator)
    assert simulator(env) is env
    forward = 1  # always +0.05 per step: from x0 in [0, 0.5), 10 to 20 steps to x >= 1
    sim, _ = play(env, lambda s: np.full(len(s), forward), episodes=4, runs=6)
    assert sim.s.shape == (6, 1)
    assert np.all((sim.lengths >= 10) & (sim.lengths <= 21)) and not sim.truncated.any()
    np.testing.assert_array_equal(sim.returns, -sim.lengths)
    backward = 0  # never reaches the end: every episode is cut at max_steps
    sim, _ = play(env, lambda s: np.full(len(s), backward), episodes=2, runs=3, max_steps=30)
    assert np.all(sim.lengths == 30) and sim.truncated.all()


def test_gymnasium_box_observations_are_a_continuous_simulator():
    batch = simulator(gym.make("CartPole-v1"))
    assert isinstance(batch, GymBox) and isinstance(batch, ContinuousSimulator)
    assert batch.low.shape == (4,) and batch.n_actions == 2
    rng = np.random.default_rng(0)
    sim, _ = play(batch, lambda s: rng.integers(2, size=len(s)), episodes=3, runs=4)
    assert sim.s.shape == (4, 4)
    assert np.all(sim.lengths >= 8) and np.all(sim.returns == sim.lengths)  # +1 per step


def test_tabular_methods_refuse_continuous_states_in_one_line():
    with pytest.raises(TypeError, match="integer states"):
        rl.td.sarsa(gym.make("CartPole-v1"), episodes=2)


def test_simulator_rejects_what_it_cannot_learn_on():
    with pytest.raises(TypeError, match="Discrete actions"):
        simulator(gym.make("Pendulum-v1"))
    with pytest.raises(TypeError, match="cannot learn on"):
        simulator(object())
    with pytest.raises(ValueError, match="episodes"):
        Episodes(
            rl.envs.make("gridworld"),
            episodes=0,
            runs=1,
            max_steps=None,
            rng=np.random.default_rng(),
        )


def test_maximization_bias_mdp_is_example_6_7():
    mdp = rl.envs.make("maximization-bias")
    A, B = mdp.state_index("A"), mdp.state_index("B")
    left, right = mdp.action_labels.index("left"), mdp.action_labels.index("right")
    assert mdp.allowed[A].sum() == 2 and mdp.allowed[B].sum() == 10
    Q = rl.dp.value_iteration(mdp).Q
    assert Q[A, right] == 0 and Q[A, left] == pytest.approx(-0.1)
    np.testing.assert_allclose(Q[B], -0.1)
    # The reward from B is exactly normal: mean -0.1, sd 1, and symmetric tails.
    rng = np.random.default_rng(0)
    n = 400_000
    s_next, r, terminated = mdp.step(np.full(n, B), rng.integers(10, size=n), rng)
    assert terminated.all()
    assert r.mean() == pytest.approx(-0.1, abs=5 / np.sqrt(n))
    assert r.std() == pytest.approx(1.0, abs=0.01)
    assert np.mean(r > 1.9) == pytest.approx(0.02275, abs=0.002)  # P(Z > 2)
    s_next, r, terminated = mdp.step(np.full(4, A), np.array([left, left, right, right]), rng)
    assert s_next.tolist() == [B, B, mdp.state_index("end")] * 1 + [mdp.state_index("end")]
    assert np.all(r == 0) and terminated.tolist() == [False, False, True, True]


@pytest.mark.parametrize(
    "method",
    [
        lambda env, **kw: rl.td.sarsa(env, episodes=30, **kw),
        lambda env, **kw: rl.td.prediction(
            env, rl.policy.uniform(env), episodes=30, alpha=0.1, **kw
        ),
        lambda env, **kw: rl.mc.on_policy_control(env, episodes=30, epsilon=0.1, **kw),
    ],
)
def test_progress_bar_shows_episodes_and_changes_no_number(method, capsys):
    grid = rl.envs.make("gridworld")
    quiet = method(grid, runs=3, rng=5)
    shown = method(grid, runs=3, rng=5, progress=True)
    np.testing.assert_array_equal(quiet.returns, shown.returns)
    err = capsys.readouterr().err
    assert "/90 [" in err and "episode/s" in err  # 3 runs x 30 episodes, on stderr
