"""TD control: convergence to DP, exact equivalences, the textbook's results, and the contract."""

import gymnasium as gym
import numpy as np
import pytest

import rlbook as rl
from rlbook.engine import learn as _learn
from rlbook.engine.traces import TRACES, TracedTable
from rlbook.reference import control as ref
from rlbook.td import control as td_control

CONTROL = {
    "sarsa": rl.td.sarsa,
    "sarsa(lam)": lambda env, **kw: rl.td.sarsa(env, lam=0.8, **kw),
    "q_learning": rl.td.q_learning,
    "expected_sarsa": rl.td.expected_sarsa,
    "double_q_learning": rl.td.double_q_learning,
    "n_step_sarsa": lambda env, **kw: rl.td.n_step_sarsa(env, n=3, **kw),
    "q_lambda": lambda env, **kw: rl.td.q_lambda(env, lam=0.8, **kw),
    "actor_critic": lambda env, epsilon=None, alpha=0.1, **kw: rl.td.actor_critic(
        env, alpha_theta=alpha, **kw
    ),
}


def chain(rewards=(1.0, -2.0, 3.0, 0.5, 2.0), gamma=0.9):
    """One action: 0 -> 1 -> ... -> L (terminal), paying rewards[t] on leaving state t."""
    L = len(rewards)
    P = np.zeros((L + 1, 1, L + 1))
    P[np.arange(L), 0, np.arange(1, L + 1)] = 1.0
    P[L, 0, L] = 1.0
    R = np.zeros((L + 1, 1))
    R[:L, 0] = rewards
    return rl.FiniteMDP.from_arrays(
        P, R, gamma=gamma, initial=np.eye(L + 1)[0], terminal=np.arange(L + 1) == L
    )


def greedy_path(mdp, Q, start, max_len=100):
    """Follow argmax_a Q(s, a) from ``start``: (return, states visited, reached a terminal)."""
    s, total, visited = start, 0.0, []
    for _ in range(max_len):
        s, r, terminated = mdp.step(s, int(np.argmax(Q[s])), 0)
        total += float(r)
        visited.append(mdp.state_labels[int(s)])
        if terminated:
            return total, visited, True
    return total, visited, False


# ---------------------------------------------------------------------- convergence to DP
@pytest.mark.slow
def test_off_policy_methods_reach_q_star_on_the_gridworld():
    grid = rl.envs.make("gridworld")
    q_star = rl.dp.value_iteration(grid).Q
    live = ~grid.terminal
    # A uniformly random behaviour (epsilon = 1) visits every pair; the task is deterministic,
    # so a constant step size converges exactly.
    for method in (
        rl.td.q_learning,
        rl.td.double_q_learning,
        lambda env, **kw: rl.td.q_lambda(env, lam=0.8, **kw),
    ):
        result = method(grid, episodes=300, alpha=0.5, epsilon=1.0, runs=4, rng=0)
        np.testing.assert_allclose(
            result.Q[:, live], q_star[None, live].repeat(4, axis=0), atol=1e-3
        )
    double = rl.td.double_q_learning(grid, episodes=300, alpha=0.5, epsilon=1.0, runs=4, rng=0)
    for Q in (double.Q1, double.Q2):
        np.testing.assert_allclose(Q[:, live], q_star[None, live].repeat(4, axis=0), atol=1e-3)


@pytest.mark.parametrize("method", [rl.td.sarsa, rl.td.expected_sarsa])
def test_on_policy_methods_with_glie_exploration_approach_q_star(method):
    grid = rl.envs.make("gridworld")
    v_star = rl.dp.value_iteration(grid).V
    result = method(grid, episodes=1000, alpha=0.5, epsilon=lambda k: 1 / (k + 1), runs=8, rng=0)
    live = ~grid.terminal
    np.testing.assert_allclose(result.V[:, live], v_star[None, live].repeat(8, axis=0), atol=0.01)
    # The greedy policy is optimal, but for a stale estimate of an action seldom tried.
    values = [rl.dp.exact_policy_evaluation(grid, pi).V for pi in result.policy]
    gaps = np.abs(np.array(values) - v_star).max(axis=1)
    assert np.sum(gaps < 1e-9) >= 6 and gaps.max() < 1.0


@pytest.mark.slow
def test_q_learning_finds_an_optimal_policy_on_slippery_frozen_lake():
    mdp = rl.FiniteMDP.from_gymnasium(gym.make("FrozenLake-v1"), gamma=0.95)
    start = int(np.flatnonzero(mdp.initial)[0])
    v_star = rl.dp.value_iteration(mdp).V[start]
    result = rl.td.q_learning(mdp, episodes=2000, alpha=0.1, epsilon=0.2, runs=16, rng=0)
    values = np.array([rl.dp.exact_policy_evaluation(mdp, pi).V[start] for pi in result.policy])
    assert np.median(values) == pytest.approx(v_star, abs=1e-6)  # most runs are optimal
    assert values.min() > 0.7 * v_star
    np.testing.assert_allclose(result.V[:, start], v_star, atol=0.05)


def test_actor_critic_learns_the_shortest_paths_of_the_gridworld():
    grid = rl.envs.make("gridworld")
    v_star = rl.dp.value_iteration(grid).V
    result = rl.td.actor_critic(grid, episodes=400, alpha_theta=0.2, alpha_w=0.5, runs=16, rng=0)
    # from a uniformly random start the shortest paths take 2.1 steps on average
    assert result.lengths[:, :5].mean() > 10 and result.lengths[:, -50:].mean() < 2.3
    # the preferred action of every state is optimal, and the critic is close to v*
    greedy = rl.policy.greedy(result.theta)
    for pi in greedy:
        np.testing.assert_allclose(rl.dp.exact_policy_evaluation(grid, pi).V, v_star, atol=1e-9)
    assert np.abs(result.V - v_star)[:, ~grid.terminal].mean() < 0.5
    np.testing.assert_allclose(result.policy.sum(axis=-1), 1.0)


# ---------------------------------------------------------------------- exact equivalences
EQUIVALENCE_ENVS = ["cliff-walking", "gridworld", "maximization-bias", "windy-gridworld"]


@pytest.mark.parametrize("name", EQUIVALENCE_ENVS)
def test_n_step_sarsa_with_n_1_is_sarsa(name):
    env = rl.envs.make(name)
    kw = dict(episodes=60, alpha=0.5, epsilon=0.1, runs=7, rng=3, max_steps=40)
    sarsa = rl.td.sarsa(env, **kw)
    assert sarsa.truncated.any() or name == "maximization-bias"  # the bootstraps are exercised
    one_step = rl.td.n_step_sarsa(env, n=1, **kw)
    np.testing.assert_array_equal(one_step.Q, sarsa.Q)
    np.testing.assert_array_equal(one_step.lengths, sarsa.lengths)


@pytest.mark.parametrize("name", EQUIVALENCE_ENVS)
def test_the_trace_update_at_lam_0_is_one_step_sarsa(name):
    env = rl.envs.make(name)
    sarsa = rl.td.sarsa(
        env, episodes=60, alpha=0.5, epsilon=0.1, lam=0.0, runs=7, rng=3, max_steps=40
    )
    for trace in TRACES:
        setup = _learn.setup(env, episodes=60, runs=7, rng=3, gamma=None, max_steps=40)
        Q, loop = td_control._sarsa(
            setup, alpha=0.5, epsilon=0.1, lam=0.0, trace=trace, initial=0.0, traces=True
        )
        np.testing.assert_array_equal(Q, sarsa.Q)
        np.testing.assert_array_equal(loop.lengths, sarsa.lengths)


@pytest.mark.parametrize("name", EQUIVALENCE_ENVS)
def test_q_lambda_with_lam_0_is_q_learning(name):
    env = rl.envs.make(name)
    kw = dict(episodes=60, alpha=0.5, epsilon=0.1, runs=7, rng=3, max_steps=40)
    np.testing.assert_array_equal(
        rl.td.q_lambda(env, lam=0.0, **kw).Q, rl.td.q_learning(env, **kw).Q
    )


@pytest.mark.parametrize("n", [1, 2, 3, 5, 9])
@pytest.mark.parametrize("max_steps", [None, 3])
def test_n_step_sarsa_is_the_book_algorithm_including_the_tail_of_each_episode(n, max_steps):
    rewards = (1.0, -2.0, 3.0, 0.5, 2.0)
    result = rl.td.n_step_sarsa(
        chain(rewards), episodes=7, n=n, alpha=0.4, epsilon=0.1, max_steps=max_steps, runs=3, rng=0
    )
    # the boxed algorithm of section 7.2, one episode at a time (one action: no choices)
    Q, _ = ref.n_step_sarsa(
        chain(rewards),
        episodes=7,
        n=n,
        alpha=0.4,
        epsilon=0.1,
        gamma=0.9,
        max_steps=max_steps or 100,
        rng=0,
    )
    expected = Q[:, 0]
    for Q in result.Q:
        np.testing.assert_allclose(Q[:, 0], expected, rtol=1e-12, atol=1e-12)
    assert result.truncated.all() == (max_steps == 3)


@pytest.mark.parametrize("trace", TRACES)
@pytest.mark.parametrize("max_steps", [None, 3])
def test_sarsa_lambda_and_q_lambda_are_the_dense_trace_algorithm(trace, max_steps):
    rewards = (1.0, -2.0, 3.0, 0.5, 2.0)
    kw = dict(
        episodes=6, alpha=0.4, epsilon=0.1, lam=0.7, trace=trace, max_steps=max_steps, runs=2, rng=0
    )
    # Sarsa(lambda) of section 12.7 with dense traces (one action: no choices)
    Q, _ = ref.sarsa_lambda(
        chain(rewards),
        episodes=6,
        alpha=0.4,
        epsilon=0.1,
        lam=0.7,
        trace=trace,
        gamma=0.9,
        max_steps=max_steps or 100,
        rng=0,
    )
    expected = Q[:, 0]
    # With one action every action is greedy: Q(lambda) never cuts and is Sarsa(lambda).
    for method in (rl.td.sarsa, rl.td.q_lambda):
        for Q in method(chain(rewards), **kw).Q:
            np.testing.assert_allclose(Q[:, 0], expected, rtol=1e-12, atol=1e-12)


def test_q_lambda_cuts_the_traces_after_an_exploratory_action():
    # Three states in a row, two actions that both move on, rewards R[s, a]; action 0 starts
    # greedy. A uniformly random behaviour tries every action sequence across 64 runs, and
    # the outcome of each run must be Watkins's for one of the 8 sequences (six of which
    # explore before a nonzero TD error, so that keeping the traces would give other values).
    L = 3
    P = np.zeros((L + 1, 2, L + 1))
    P[np.arange(L), :, np.arange(1, L + 1)] = 1.0
    P[L, :, L] = 1.0
    R = np.array([[0.0, 0.5], [0.25, -1.0], [2.0, 1.5], [0.0, 0.0]])
    mdp = rl.FiniteMDP.from_arrays(
        P, R, gamma=0.9, initial=np.eye(L + 1)[0], terminal=np.arange(L + 1) == L
    )
    Q0 = np.array([[1.0, 0.0]] * L + [[0.0, 0.0]])
    # Watkins's Q(lambda) of rlbook.reference, replacing traces cut before an action that is
    # not greedy for the current Q: 64 of its runs play the 8 sequences, one outcome each.
    rng = np.random.default_rng(1)
    expected = []
    for _ in range(64):
        Q, _ = ref.q_lambda(mdp, episodes=1, alpha=0.5, epsilon=1.0, lam=0.8, initial=Q0, rng=rng)
        if not any(np.abs(Q - e).max() < 1e-12 for e in expected):
            expected.append(Q)
    assert len(expected) == 2**L  # every sequence, each with an outcome of its own
    result = rl.td.q_lambda(
        mdp, episodes=1, alpha=0.5, epsilon=1.0, lam=0.8, initial=Q0, runs=64, rng=0
    )
    which = [[np.abs(Q - e).max() < 1e-12 for e in expected] for Q in result.Q]
    assert all(any(row) for row in which)  # every run is one of the sequences...
    assert np.all(np.any(which, axis=0))  # ...and every sequence was played


def test_actor_critic_with_one_action_is_td0():
    mdp = chain()
    result = rl.td.actor_critic(mdp, episodes=20, alpha_theta=0.3, alpha_w=0.2, runs=2, rng=0)
    td0 = rl.td.prediction(mdp, np.ones((6, 1)), episodes=20, alpha=0.2, runs=2, rng=0)
    np.testing.assert_allclose(result.V, td0.V, rtol=1e-12)
    np.testing.assert_array_equal(result.theta, 0.0)  # 1{a = A} - pi(a | S) = 0


@pytest.mark.parametrize("trace", TRACES)
@pytest.mark.parametrize("decay", [0.0, 0.5, 0.9, 1.0])
def test_scaled_traces_equal_dense_traces(trace, decay):
    rng = np.random.default_rng(0)
    runs, S, A = 5, 4, 3
    Q = rng.standard_normal((runs, S, A))
    table, z, run = TracedTable(Q), np.zeros_like(Q), np.arange(runs)
    for _ in range(400):
        s, a, alpha = rng.integers(S, size=runs), rng.integers(A, size=runs), 0.3
        table.decay(decay)
        z *= decay
        table.visit(s, a, trace, alpha)
        z[run, s, a] = {
            "accumulating": z[run, s, a] + 1,
            "replacing": 1.0,
            "dutch": (1 - alpha) * z[run, s, a] + 1,
        }[trace]
        x = 0.1 * rng.standard_normal(runs)
        table.update(x)
        Q += x[:, None, None] * z
        cut = rng.random(runs) < 0.05
        table.clear(cut)
        z[cut] = 0.0
        np.testing.assert_allclose(table.rows(s), Q[run, s], rtol=0, atol=1e-12)
    np.testing.assert_allclose(table.table(), Q, atol=1e-12)
    np.testing.assert_allclose(table.trace(), z, atol=1e-12)
    assert table.c.min() >= 2.0**-10  # renormalised along the way (decay 0.5 and 0.9)


@pytest.mark.parametrize("name", [n for n in CONTROL if n != "actor_critic"])
def test_each_episode_starts_from_the_values_its_predecessor_left(name):
    # One state, two actions that end the episode: 'bad' pays -1, 'good' 0. Optimistic
    # initial values make 'bad' greedy at first; after one episode (alpha = 1) 'good' is.
    P = np.zeros((2, 2, 2))
    P[:, :, 1] = 1.0
    mdp = rl.FiniteMDP.from_arrays(
        P,
        np.array([[-1.0, 0.0], [0.0, 0.0]]),
        gamma=1.0,
        initial=[1.0, 0.0],
        terminal=[False, True],
    )
    result = CONTROL[name](
        mdp,
        episodes=4,
        alpha=1.0,
        epsilon=0.0,
        runs=3,
        rng=0,
        initial=np.array([[1.0, 0.5], [0.0, 0.0]]),
    )
    # (Double Q-learning updates one of its two tables per step: 'good' wins from episode 2,
    # and then may tie with 'bad'.)
    last = 2 if name == "double_q_learning" else 4
    np.testing.assert_array_equal(result.returns[:, :last], [[-1.0, 0.0, 0.0, 0.0][:last]] * 3)


# ---------------------------------------------------------------------- the textbook's results
@pytest.mark.slow
def test_example_6_6_sarsa_walks_safely_and_q_learning_along_the_edge():
    cliff = rl.envs.make("cliff-walking")
    start = cliff.state_index((3, 0))
    kw = dict(episodes=500, alpha=0.5, epsilon=0.1, runs=50, rng=1)
    sarsa, q = rl.td.sarsa(cliff, **kw), rl.td.q_learning(cliff, **kw)
    # online performance over the last 200 episodes: Sarsa about -25, Q-learning about -50
    online_sarsa, online_q = sarsa.returns[:, -200:].mean(), q.returns[:, -200:].mean()
    assert online_sarsa > -35 and online_q < -40 and online_sarsa - online_q > 15
    # Q-learning's greedy path is the optimal one, along the cliff edge: 13 steps, return -13
    for Q in q.Q:
        total, visited, reached = greedy_path(cliff, Q, start)
        assert reached and total == -13 and all(row >= 2 for row, _ in visited)
    # Sarsa's is longer and keeps away from the edge
    paths = [greedy_path(cliff, Q, start) for Q in sarsa.Q]
    safe = [
        reached and total < -13 and min(row for row, _ in visited) <= 1
        for total, visited, reached in paths
    ]
    assert np.mean(safe) >= 0.7
    assert sum(total == -13 for total, _, _ in paths) <= 2


def test_figure_6_5_double_q_learning_removes_the_maximization_bias():
    mdp = rl.envs.make("maximization-bias")
    kw = dict(episodes=300, alpha=0.1, epsilon=0.1, runs=1000, rng=0)
    # going left from A is an episode of two steps
    left_q = (rl.td.q_learning(mdp, **kw).lengths == 2).mean(axis=0)
    left_double = (rl.td.double_q_learning(mdp, **kw).lengths == 2).mean(axis=0)
    assert left_q[:3].mean() == pytest.approx(0.5, abs=0.05)  # ties at first
    assert left_q[10:50].mean() > 0.75  # the bias: B looks better than it is
    assert left_double[10:50].mean() < 0.45
    assert left_double[1:].max() < left_q[1:].max() - 0.3
    # eventually both prefer right; Double Q-learning goes left only when it explores: 5%
    assert left_double[-100:].mean() == pytest.approx(0.05, abs=0.025)
    assert left_q[-100:].mean() > left_double[-100:].mean()


def test_n_step_methods_learn_more_from_one_episode():
    # Figure 7.4's point: with reward only at the end, one episode of Sarsa changes one
    # value, n-step Sarsa up to n, Sarsa(lambda) every pair of the episode.
    walk = rl.envs.make("random-walk", n=19, rewards=(0.0, 1.0))
    kw = dict(episodes=1, alpha=0.5, epsilon=0.1, runs=200, rng=0)

    def changed(result):  # per run whose episode ended on the right: (values changed, length)
        right = result.returns[:, 0] == 1.0
        return (result.Q[right] != 0).sum(axis=(1, 2)), result.lengths[right, 0]

    sarsa, _ = changed(rl.td.sarsa(walk, **kw))
    n_step, _ = changed(rl.td.n_step_sarsa(walk, n=5, **kw))
    traced, length = changed(rl.td.sarsa(walk, lam=0.9, **kw))
    assert sarsa.size > 20 and np.all(sarsa == 1)
    assert np.all((n_step >= 2) & (n_step <= 5)) and np.mean(n_step == 5) > 0.5
    assert np.all(traced[length > 20] > 5)


# ---------------------------------------------------------------------- gymnasium directly
def test_q_learning_on_a_gymnasium_environment_finds_the_goal():
    env = gym.make("FrozenLake-v1", is_slippery=False)
    result = rl.td.q_learning(env, episodes=400, alpha=0.5, epsilon=0.1, gamma=0.9, runs=4, rng=0)
    assert result.Q.shape == (4, 16, 4)
    assert np.all(result.returns[:, -100:].mean(axis=1) > 0.5)
    for Q in result.Q:  # the greedy policy walks to the goal in 6 steps
        s, _ = env.reset(seed=0)
        steps, terminated = 0, False
        while not terminated and steps < 20:
            s, r, terminated, _, _ = env.step(int(np.argmax(Q[s])))
            steps += 1
        assert (steps, r) == (6, 1.0)


# ---------------------------------------------------------------------- the contract
@pytest.mark.parametrize("name", list(CONTROL))
def test_same_seed_same_result_and_other_seeds_differ(name):
    cliff = rl.envs.make("cliff-walking")
    method = CONTROL[name]
    kw = dict(episodes=20, alpha=0.5, epsilon=0.1, runs=3, max_steps=200)
    a, b = method(cliff, rng=5, **kw), method(cliff, rng=np.random.default_rng(5), **kw)
    values = "theta" if name == "actor_critic" else "Q"
    np.testing.assert_array_equal(getattr(a, values), getattr(b, values))
    np.testing.assert_array_equal(a.returns, b.returns)
    assert a.seed == 5 and b.seed is None
    c = method(cliff, rng=6, **kw)
    assert not np.array_equal(a.returns, c.returns)


@pytest.mark.parametrize("name", list(CONTROL))
def test_shapes_with_and_without_a_runs_axis(name):
    grid = rl.envs.make("gridworld")
    method = CONTROL[name]
    one = method(grid, episodes=5, alpha=0.5, epsilon=0.1, rng=0)
    many = method(grid, episodes=5, alpha=0.5, epsilon=0.1, runs=3, rng=0)
    values = "theta" if name == "actor_critic" else "Q"
    assert getattr(one, values).shape == (16, 4) and getattr(many, values).shape == (3, 16, 4)
    assert one.returns.shape == one.lengths.shape == one.truncated.shape == (5,)
    assert many.returns.shape == (3, 5) and many.V.shape == (3, 16)
    assert one.policy.shape == (16, 4)
    # every step of the gridworld pays -1 and gamma = 1: the return is minus the length
    np.testing.assert_array_equal(many.returns, -many.lengths)
    assert name.split("(")[0] in repr(many)


@pytest.mark.parametrize("name", list(CONTROL))
def test_max_steps_truncates_episodes_that_would_not_end(name):
    # A uniformly random walk on the cliff takes thousands of steps to reach the goal.
    cliff = rl.envs.make("cliff-walking")
    method = CONTROL[name]
    result = method(cliff, episodes=30, alpha=1.0, epsilon=1.0, max_steps=25, runs=4, rng=0)
    assert result.lengths.max() == 25
    assert np.all(result.lengths[result.truncated] == 25)  # (an episode may also end at 25)
    assert result.truncated.mean() > 0.8
    values = result.theta if name == "actor_critic" else result.Q
    assert np.all(np.isfinite(values)) and np.all(np.isfinite(result.returns))


def test_double_q_result_keeps_both_tables():
    result = rl.td.double_q_learning(
        rl.envs.make("gridworld"), episodes=30, alpha=0.5, epsilon=0.5, rng=0
    )
    assert isinstance(result, rl.td.DoubleQResult) and isinstance(result, _learn.ControlResult)
    np.testing.assert_array_equal(result.Q, (result.Q1 + result.Q2) / 2)
    assert not np.array_equal(result.Q1, result.Q2)


def test_the_result_does_not_share_memory_with_the_caller():
    grid = rl.envs.make("gridworld")
    initial = np.zeros((16, 4))
    rl.td.q_lambda(grid, episodes=5, initial=initial, rng=0)
    rl.td.sarsa(grid, episodes=5, lam=0.5, initial=initial, rng=0)
    np.testing.assert_array_equal(initial, 0.0)


# ---------------------------------------------------------------------- bad input
BAD = [
    ({"alpha": 0.0}, r"alpha must be in \(0, 1\], got 0"),
    ({"alpha": 1.5}, r"alpha must be in \(0, 1\], got 1.5"),
    ({"epsilon": -0.1}, r"epsilon must be in \[0, 1\], got -0.1"),
    ({"epsilon": 1.1}, r"epsilon must be in \[0, 1\], got 1.1"),
    ({"episodes": 0}, r"episodes must be an integer >= 1, got 0"),
    ({"runs": 0}, r"runs must be an integer >= 1, got 0"),
    ({"max_steps": 0}, r"max_steps must be an integer >= 1, got 0"),
    ({"gamma": 1.5}, r"gamma must be in \[0, 1\], got 1.5"),
]


@pytest.mark.parametrize("name", [n for n in CONTROL if n != "actor_critic"])
@pytest.mark.parametrize("bad, message", BAD)
def test_bad_common_keywords(name, bad, message):
    kw = {"episodes": 2, "alpha": 0.5, "epsilon": 0.1, **bad}
    with pytest.raises(ValueError, match=message):
        CONTROL[name](rl.envs.make("gridworld"), **kw)


@pytest.mark.parametrize("method", [rl.td.sarsa, rl.td.q_lambda])
def test_bad_lam_and_trace(method):
    grid = rl.envs.make("gridworld")
    for lam in (-0.1, 1.5):
        with pytest.raises(ValueError, match=r"lam must be in \[0, 1\]"):
            method(grid, episodes=2, lam=lam)
    with pytest.raises(ValueError, match=r"unknown trace 'replace' \(did you mean 'replacing'\?\)"):
        method(grid, episodes=2, lam=0.5, trace="replace")


def test_bad_n_beta_and_schedules():
    grid = rl.envs.make("gridworld")
    with pytest.raises(ValueError, match=r"n must be an integer >= 1, got 0"):
        rl.td.n_step_sarsa(grid, episodes=2, n=0)
    with pytest.raises(TypeError, match=r"n must be an integer, got 2.5"):
        rl.td.n_step_sarsa(grid, episodes=2, n=2.5)
    with pytest.raises(ValueError, match=r"alpha_w must be in \(0, 1\], got 0"):
        rl.td.actor_critic(grid, episodes=2, alpha_w=0.0)
    with pytest.raises(ValueError, match=r"alpha_theta must be in \(0, 1\], got 2"):
        rl.td.actor_critic(grid, episodes=2, alpha_theta=2.0)
    with pytest.raises(ValueError, match=r"the epsilon schedule gave .* outside \[0, 1\]"):
        rl.td.q_learning(grid, episodes=2, epsilon=lambda k: 2.0 + 0 * k)
    with pytest.raises(ValueError, match=r"initial must be a number or an array of shape"):
        rl.td.sarsa(grid, episodes=2, initial=np.zeros(3))
