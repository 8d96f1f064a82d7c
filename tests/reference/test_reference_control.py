"""The fast TD control methods (``rl.td``) against their plain references (rlbook.reference).

The two sides cannot share a random stream, so the tests make them comparable in three ways:

* shared choices: on a deterministic task from a fixed start, with epsilon = 0 and initial
  values without ties, both sides walk the same greedy paths whatever their seeds, so Q and
  the returns must agree to rounding;
* enumerated choices: on a corridor whose two actions both move on, a run is one of a few
  action sequences; the fast runs and the reference runs must reach the same set of
  outcomes, each as often (within a few standard errors);
* agreement in distribution: where the choices change the path, the mean learning curve of
  N fast runs and that of N reference runs agree within a few standard errors.
"""

import functools

import numpy as np
import pytest
import scipy.stats

import rlbook as rl
from rlbook.reference import control as ref

TRACES = ["replacing", "accumulating", "dutch"]

# name: (fast function, reference function, extra keywords of both)
METHODS = {
    "sarsa": (rl.td.sarsa, ref.sarsa, {}),
    "q_learning": (rl.td.q_learning, ref.q_learning, {}),
    "expected_sarsa": (rl.td.expected_sarsa, ref.expected_sarsa, {}),
    "double_q_learning": (rl.td.double_q_learning, ref.double_q_learning, {}),
    "n_step_sarsa(n=2)": (rl.td.n_step_sarsa, ref.n_step_sarsa, {"n": 2}),
    "n_step_sarsa(n=4)": (rl.td.n_step_sarsa, ref.n_step_sarsa, {"n": 4}),
    **{
        f"sarsa(lam, {trace})": (rl.td.sarsa, ref.sarsa_lambda, {"lam": 0.8, "trace": trace})
        for trace in TRACES
    },
    **{
        f"q_lambda({trace})": (rl.td.q_lambda, ref.q_lambda, {"lam": 0.8, "trace": trace})
        for trace in TRACES
    },
    "actor_critic": (rl.td.actor_critic, ref.actor_critic, {"alpha_w": 0.3}),
}
#: The methods whose choices are all epsilon-greedy in Q (no coin, no softmax).
GREEDY = [name for name in METHODS if name not in ("double_q_learning", "actor_critic")]


def run_fast(name, mdp, *, runs, rng, epsilon, **kw):
    """The fast method's runs: (learned numbers (runs, d), its result)."""
    fast, _, extra = METHODS[name]
    if name != "actor_critic":
        kw["epsilon"] = epsilon
    else:  # the actor's step size is alpha^theta
        kw["alpha_theta"] = kw.pop("alpha")
    result = fast(mdp, runs=runs, rng=rng, **extra, **kw)
    if name == "double_q_learning":
        tables = [result.Q1, result.Q2]
    elif name == "actor_critic":
        tables = [result.theta, result.V]
    else:
        tables = [result.Q]
    return np.concatenate([T.reshape(runs, -1) for T in tables], axis=1), result


def run_reference(name, mdp, *, runs, rng, epsilon, **kw):
    """``runs`` reference runs on one Generator: (learned (runs, d), returns (runs, episodes))."""
    _, reference, extra = METHODS[name]
    if name != "actor_critic":
        kw["epsilon"] = epsilon
    else:
        kw["alpha_theta"] = kw.pop("alpha")
    rng = np.random.default_rng(rng)
    outs = [reference(mdp, rng=rng, **extra, **kw) for _ in range(runs)]
    learned = np.array([np.concatenate([np.ravel(T) for T in out[:-1]]) for out in outs])
    return learned, np.array([out[-1] for out in outs])


# ---------------------------------------------------------------------- shared choices
DETERMINISTIC = {  # name: (start, episodes, max_steps)
    "gridworld": ((1, 2), 40, 12),
    "cliff-walking": ((3, 0), 8, 40),
}


@pytest.mark.parametrize("env", list(DETERMINISTIC))
@pytest.mark.parametrize("name", GREEDY)
def test_greedy_paths_on_a_deterministic_task_are_the_reference_paths(name, env):
    start, episodes, max_steps = DETERMINISTIC[env]
    mdp = rl.envs.make(env).with_initial(start)
    Q0 = np.random.default_rng(42).uniform(-1.0, 0.0, (mdp.n_states, mdp.n_actions))
    kw = dict(episodes=episodes, alpha=0.5, epsilon=0.0, initial=Q0, max_steps=max_steps)
    fast, result = run_fast(name, mdp, runs=2, rng=0, **kw)
    expected, returns = run_reference(name, mdp, runs=1, rng=1, **kw)
    np.testing.assert_allclose(fast, expected.repeat(2, axis=0), rtol=1e-12, atol=1e-10)
    np.testing.assert_array_equal(result.returns, returns.repeat(2, axis=0))
    assert result.truncated.any()  # so the bootstrap at a cut is compared too


# ---------------------------------------------------------------------- enumerated choices
def corridor():
    """States 0 -> 1 -> 2 (terminal); both actions move on, paying R[s, a]; gamma = 0.9."""
    P = np.zeros((3, 2, 3))
    P[0, :, 1] = P[1, :, 2] = P[2, :, 2] = 1.0
    R = np.array([[0.3, -0.7], [1.1, 0.4], [0.0, 0.0]])
    return rl.FiniteMDP.from_arrays(P, R, gamma=0.9, initial=[1, 0, 0],
                                    terminal=[False, False, True])  # fmt: skip


def distinct(rows, tol=1e-10):
    """The distinct rows of ``rows`` (n, d) up to ``tol``, and the index of each row's one."""
    found, index = [], []
    for row in rows:
        match = [k for k, d in enumerate(found) if np.abs(row - d).max() < tol]
        if not match:
            found.append(row)
        index.append(match[0] if match else len(found) - 1)
    return np.array(found), np.array(index)


@pytest.mark.parametrize("name", list(METHODS))
def test_every_fast_run_is_a_reference_run_and_as_frequent(name):
    # Two episodes of two choices each: 16 action sequences (Double Q-learning: one episode
    # of two actions and two coins), each ending with other numbers; epsilon = 0.8 explores
    # with probability 0.4 per step (two actions).
    mdp, runs = corridor(), 300
    episodes = 1 if name == "double_q_learning" else 2
    kw = dict(episodes=episodes, alpha=0.5, epsilon=0.8, max_steps=100)
    # initial values without ties (the critic's V for the actor-critic, Q for the others)
    Q0, V0 = [[0.2, -0.1], [0.5, 0.8], [0.0, 0.0]], [0.3, -0.2, 0.0]
    kw["initial"] = V0 if name == "actor_critic" else Q0
    reference, ref_returns = run_reference(name, mdp, runs=runs, rng=2, **kw)
    fast, result = run_fast(name, mdp, runs=runs, rng=1, **kw)
    outcomes, ref_index = distinct(np.hstack([reference, ref_returns]))
    assert len(outcomes) == 16  # the reference played every sequence
    gap = np.abs(np.hstack([fast, result.returns])[:, None, :] - outcomes[None]).max(axis=2)
    assert np.all(gap.min(axis=1) < 1e-10)  # every fast run is one of them, to rounding...
    fast_count = np.bincount(gap.argmin(axis=1), minlength=16)
    ref_count = np.bincount(ref_index, minlength=16)
    assert np.all(fast_count > 0)  # ...every one was played...
    # ...and as often: the chi-square statistic of two samples of the same size, against
    # its 1 - 1e-4 quantile (15 degrees of freedom)
    chi2 = np.sum((fast_count - ref_count) ** 2 / (fast_count + ref_count))
    assert chi2 < scipy.stats.chi2.isf(1e-4, df=15), (chi2, fast_count, ref_count)


# ---------------------------------------------------------------------- in distribution
def same_curve(fast, reference, blocks=4):
    """z-scores of the difference of the mean of each block of episodes (runs as samples)."""
    f = np.array([block.mean(axis=1) for block in np.array_split(fast, blocks, axis=1)])
    r = np.array([block.mean(axis=1) for block in np.array_split(reference, blocks, axis=1)])
    se = np.sqrt(f.var(axis=1, ddof=1) / f.shape[1] + r.var(axis=1, ddof=1) / r.shape[1])
    return (f.mean(axis=1) - r.mean(axis=1)) / np.maximum(se, 1e-12)


def two_routes():
    """Example 6.6 in two steps: from the start, 'safe' reaches the goal for -3, 'edge' goes
    to the edge for -1, and from there 'on' reaches the goal for -1 while 'off' falls for
    -100. The edge is optimal (-2), but an epsilon-greedy walker falls off it."""
    P = np.zeros((3, 2, 3))
    P[0, 0, 1] = P[0, 1, 2] = 1.0
    P[1, :, 2] = P[2, :, 2] = 1.0
    R = np.array([[-1.0, -3.0], [-1.0, -100.0], [0.0, 0.0]])
    return rl.FiniteMDP.from_arrays(P, R, gamma=1.0, initial=[1, 0, 0],
                                    terminal=[False, False, True])  # fmt: skip


@functools.cache
def two_route_returns(name):
    """Returns (runs, episodes) of 30 fast and 30 reference runs of ``name`` on two_routes."""
    kw = dict(episodes=40, alpha=0.5, epsilon=0.3, runs=30)
    _, fast = run_fast(name, two_routes(), rng=7, **kw)
    _, reference = run_reference(name, two_routes(), rng=8, **kw)
    return fast.returns, reference


CURVES = ["sarsa", "q_learning", "expected_sarsa", "double_q_learning", "n_step_sarsa(n=2)",
          "sarsa(lam, accumulating)", "q_lambda(replacing)", "actor_critic"]  # fmt: skip


@pytest.mark.parametrize("name", CURVES)
def test_learning_curves_agree_in_distribution(name):
    fast, reference = two_route_returns(name)
    z = same_curve(fast, reference)
    assert np.all(np.abs(z) < 4), z


def test_example_6_6_sarsa_keeps_off_the_edge_and_q_learning_falls():
    # Online, over the last 20 episodes: Sarsa about -5 (mostly safe), Q-learning about -13
    for side in (0, 1):  # fast, then reference
        sarsa, q = two_route_returns("sarsa")[side], two_route_returns("q_learning")[side]
        assert sarsa[:, 20:].mean() > -7.5 and q[:, 20:].mean() < -10
    # which the comparison of curves tells apart: it has the power to fail
    z = same_curve(two_route_returns("q_learning")[0], two_route_returns("sarsa")[1], blocks=2)
    assert z[1] < -4


def test_figure_6_5_the_maximization_bias_of_both_sides():
    # Going left from A is the only episode with a nonzero return (B's reward is N(-0.1, 1)).
    mdp, kw = rl.envs.make("maximization-bias"), dict(episodes=25, alpha=0.1, epsilon=0.1)
    left = {}
    for name in ("q_learning", "double_q_learning"):
        _, fast = run_fast(name, mdp, runs=60, rng=0, **kw)
        _, reference = run_reference(name, mdp, runs=60, rng=1, **kw)
        left[name] = fast.returns != 0, reference != 0
        assert np.all(np.abs(same_curve(*left[name], blocks=3)) < 4)
    for side in (0, 1):
        assert left["q_learning"][side][:, 10:].mean() > 0.75  # the bias
        assert left["double_q_learning"][side][:, 10:].mean() < 0.5


@pytest.mark.parametrize("name", ["q_learning", "q_lambda(replacing)", "double_q_learning"])
def test_off_policy_references_reach_q_star(name):
    # A uniformly random behaviour on the deterministic gridworld, alpha = 1: once every pair
    # has been backed up after its successors, Q is q* exactly.
    grid = rl.envs.make("gridworld")
    q_star = rl.dp.q_from_v(grid, rl.dp.value_iteration(grid).V)
    live = ~grid.terminal
    learned, _ = run_reference(name, grid, runs=1, rng=0, episodes=120, alpha=1.0, epsilon=1.0)
    for Q in learned[0].reshape(-1, *q_star.shape):  # Q, or Q1 and Q2
        np.testing.assert_allclose(Q[live], q_star[live], rtol=0, atol=1e-12)


# ---------------------------------------------------------------------- the references' contract
@pytest.mark.parametrize("name", ["sarsa", "double_q_learning", "n_step_sarsa(n=2)",
                                  "actor_critic"])  # fmt: skip
def test_reference_same_seed_same_result(name):
    kw = dict(episodes=5, alpha=0.5, epsilon=0.1, max_steps=50)
    grid = rl.envs.make("gridworld")
    a = run_reference(name, grid, runs=1, rng=3, **kw)
    b = run_reference(name, grid, runs=1, rng=np.random.default_rng(3), **kw)
    c = run_reference(name, grid, runs=1, rng=4, **kw)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.array_equal(a[1], c[1])


def test_reference_traces_and_action_helpers():
    assert [ref.bump(0.5, trace, alpha=0.2) for trace in TRACES] == [1.0, 1.5, 1.4]
    with pytest.raises(ValueError, match="trace must be"):
        ref.bump(0.5, "replace", alpha=0.2)
    allowed = np.array([True, True, False, True])
    q = np.array([1.0, 2.0, 5.0, 2.0])
    rng = np.random.default_rng(0)
    picks = [ref.greedy(q, allowed, rng) for _ in range(200)]
    assert set(picks) == {1, 3}  # ties at random, never an action outside A(s)
    assert ref.expected_value(q, allowed, 0.3) == pytest.approx(0.7 * 2.0 + 0.3 * 5.0 / 3)
    np.testing.assert_allclose(ref.softmax(np.zeros(4), allowed), [1 / 3, 1 / 3, 0, 1 / 3])
