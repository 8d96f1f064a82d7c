"""TD prediction: convergence to v_pi, the equivalences of chapters 7 and 12, batch updating.

The references are the naive versions of :mod:`rlbook.reference.td` (one run, one episode
at a time, Python loops written from the book's boxes and definitions) and, for batch
updating, the two below. The library's lockstep methods must agree with them on the very
same episodes, which :func:`replay` regenerates from the seed (the policy's draws and the
simulator's are the only randomness, in the same order).
"""

import warnings

import numpy as np
import pytest

import rlbook as rl
from rlbook.engine.episodes import Episodes
from rlbook.reference import td as ref


def walk5():
    return rl.envs.make("random-walk")


def walk19():
    return rl.envs.make("random-walk", n=19, rewards=(-1.0, 1.0))


def v_pi(mdp):
    return rl.dp.exact_policy_evaluation(mdp, rl.policy.uniform(mdp)).V


def start_values(mdp, seed):
    """Random initial values, 0 at the terminal states (where every method keeps V at 0)."""
    return np.where(mdp.terminal, 0.0, np.random.default_rng(seed).normal(size=mdp.n_states))


def replay(mdp, pi, *, episodes, runs, seed, max_steps=None):
    """The episodes a method sees with ``rng=seed``: per run, per episode, a list of
    (S_t, R_{t+1}, S_{t+1}, terminated)."""
    rng = np.random.default_rng(seed)
    sim = Episodes(mdp, episodes=episodes, runs=runs, max_steps=max_steps, rng=rng)
    out = [[[] for _ in range(episodes)] for _ in range(runs)]
    while sim.running:
        t = sim.step(rl.policy.sample(pi, sim.s, rng))
        for i in np.flatnonzero(t.active):
            step = (int(t.s[i]), float(t.r[i]), int(t.s_next[i]), bool(t.terminated[i]))
            out[i][t.episode[i]].append(step)
    return out


def book(run):
    """One run's episodes as the (S, R) pairs of :mod:`rlbook.reference.td`."""
    return [
        (
            np.array([s for s, _, _, _ in episode] + [episode[-1][2]]),
            np.array([np.nan] + [r for _, r, _, _ in episode]),
        )
        for episode in run
    ]


# ---------------------------------------------------------------------- batch references
def certainty_equivalence(episodes, S, gamma, initial):
    """The values of the maximum-likelihood model of the episodes (section 6.3)."""
    N, C, b = np.zeros(S), np.zeros((S, S)), np.zeros(S)
    for episode in episodes:
        for s, r, s2, terminated in episode:
            N[s] += 1
            b[s] += r
            if not terminated:
                C[s, s2] += 1
    seen = N > 0
    P = C[np.ix_(seen, seen)] / N[seen, None]
    V = np.array(initial, dtype=float)
    V[seen] = np.linalg.solve(np.eye(seen.sum()) - gamma * P, b[seen] / N[seen])
    return V


def sample_averages(episodes, S, gamma, initial):
    """Every-visit averages of the returns from each state."""
    total, N = np.zeros(S), np.zeros(S)
    for episode in episodes:
        G = 0.0
        for s, r, _, _ in reversed(episode):
            G = r + gamma * G
            total[s] += G
            N[s] += 1
    V = np.array(initial, dtype=float)
    V[N > 0] = total[N > 0] / N[N > 0]
    return V


# ---------------------------------------------------------------------- convergence to v_pi
METHODS = {
    "td0": lambda mdp, pi, **kw: rl.td.prediction(mdp, pi, **kw),
    "td-lambda-accumulating": lambda mdp, pi, **kw: rl.td.prediction(mdp, pi, lam=0.6, **kw),
    "td-lambda-replacing": lambda mdp, pi, **kw: rl.td.prediction(
        mdp, pi, lam=0.6, trace="replacing", **kw
    ),
    "td-lambda-dutch": lambda mdp, pi, **kw: rl.td.prediction(
        mdp, pi, lam=0.6, trace="dutch", **kw
    ),
    "n-step": lambda mdp, pi, **kw: rl.td.n_step_prediction(mdp, pi, n=4, **kw),
    "lambda-return": lambda mdp, pi, **kw: rl.td.lambda_return_prediction(mdp, pi, lam=0.6, **kw),
    "true-online": lambda mdp, pi, **kw: rl.td.true_online_prediction(mdp, pi, lam=0.6, **kw),
}


@pytest.mark.parametrize("name", list(METHODS))
def test_every_method_converges_to_v_pi_on_the_5_state_walk(name):
    mdp = walk5()
    initial = np.where(mdp.terminal, 0.0, 0.5)
    result = METHODS[name](
        mdp, rl.policy.uniform(mdp), episodes=300, alpha=0.03, runs=20, initial=initial, rng=1
    )
    estimate = result.history[:, -100:].mean(axis=(0, 1))  # mean over runs and late episodes
    np.testing.assert_allclose(estimate, v_pi(mdp), atol=0.03)
    np.testing.assert_allclose(v_pi(mdp)[1:6], np.arange(1, 6) / 6)


@pytest.mark.parametrize(
    "name", ["td0", "td-lambda-replacing", "n-step", "lambda-return", "true-online"]
)
def test_methods_converge_to_v_pi_on_the_19_state_walk(name):
    mdp = walk19()
    true = v_pi(mdp)
    np.testing.assert_allclose(true[1:20], np.linspace(-0.9, 0.9, 19), atol=1e-12)
    result = METHODS[name](mdp, rl.policy.uniform(mdp), episodes=150, alpha=0.1, runs=50, rng=2)
    estimate = result.history[:, -75:].mean(axis=(0, 1))
    np.testing.assert_allclose(estimate, true, atol=0.12)
    assert np.sqrt(np.mean((estimate - true)[1:20] ** 2)) < 0.07
    error = result.rms_error(true, ~mdp.terminal).mean(axis=0)
    assert error[0] == pytest.approx(np.sqrt(np.mean(true[1:20] ** 2)))
    assert error[-1] < 0.3 * error[0]


# ---------------------------------------------------------------------- equivalences of the notes
def test_td_lambda_with_each_trace_is_the_backward_view_step_by_step():
    mdp = walk5()
    pi = rl.policy.uniform(mdp)
    V0 = start_values(mdp, 9)
    episodes = replay(mdp, pi, episodes=6, runs=3, seed=4)
    for trace in rl.td.TRACES:
        result = rl.td.prediction(
            mdp,
            pi,
            episodes=6,
            alpha=0.2,
            lam=0.7,
            trace=trace,
            gamma=0.9,
            initial=V0,
            runs=3,
            rng=4,
        )
        for i in range(3):
            _, expected = ref.td_lambda(
                mdp,
                pi,
                episodes=book(episodes[i]),
                alpha=0.2,
                lam=0.7,
                gamma=0.9,
                trace=trace,
                initial=V0,
            )
            np.testing.assert_allclose(result.history[i], expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("gamma, max_steps", [(1.0, None), (0.9, None), (0.95, 12)])
def test_offline_td_lambda_equals_the_offline_lambda_return_algorithm(gamma, max_steps):
    mdp = walk19()
    pi = rl.policy.uniform(mdp)
    V0 = start_values(mdp, 0)
    common = dict(
        episodes=8, alpha=0.1, gamma=gamma, initial=V0, max_steps=max_steps, runs=5, rng=3
    )
    for lam in (0.0, 0.5, 0.9, 1.0):
        backward = rl.td.prediction(mdp, pi, lam=lam, offline=True, **common)
        forward = rl.td.lambda_return_prediction(mdp, pi, lam=lam, summed=True, **common)
        np.testing.assert_array_equal(backward.lengths, forward.lengths)  # the same episodes
        np.testing.assert_allclose(backward.history, forward.history, rtol=0, atol=1e-10)
        assert not np.allclose(forward.V, V0)


@pytest.mark.parametrize("summed", [False, True])
@pytest.mark.parametrize("make, gamma, max_steps", [(walk5, 1.0, None), (walk19, 0.9, 15)])
def test_lambda_return_is_the_weighted_sum_of_n_step_returns(summed, make, gamma, max_steps):
    mdp = make()
    pi = rl.policy.uniform(mdp)
    V0 = start_values(mdp, 1)
    episodes = replay(mdp, pi, episodes=3, runs=3, seed=5, max_steps=max_steps)
    for lam in (0.0, 0.8, 1.0):
        result = rl.td.lambda_return_prediction(
            mdp,
            pi,
            episodes=3,
            lam=lam,
            alpha=0.3,
            summed=summed,
            gamma=gamma,
            initial=V0,
            max_steps=max_steps,
            runs=3,
            rng=5,
        )
        for i in range(3):
            _, expected = ref.offline_lambda_return(
                mdp,
                pi,
                episodes=book(episodes[i]),
                lam=lam,
                alpha=0.3,
                gamma=gamma,
                summed=summed,
                initial=V0,
            )
            np.testing.assert_allclose(result.history[i], expected, rtol=0, atol=1e-10)


@pytest.mark.parametrize("gamma, max_steps", [(1.0, None), (0.9, None), (0.9, 4)])
def test_true_online_td_lambda_equals_the_online_lambda_return_algorithm(gamma, max_steps):
    mdp = walk5()
    pi = rl.policy.uniform(mdp)
    V0 = start_values(mdp, 2)
    episodes = replay(mdp, pi, episodes=4, runs=3, seed=6, max_steps=max_steps)
    for lam in (0.0, 0.7, 1.0):
        result = rl.td.true_online_prediction(
            mdp,
            pi,
            episodes=4,
            lam=lam,
            alpha=0.3,
            gamma=gamma,
            initial=V0,
            max_steps=max_steps,
            runs=3,
            rng=6,
        )
        for i in range(3):
            _, expected = ref.online_lambda_return(
                mdp, pi, episodes=book(episodes[i]), lam=lam, alpha=0.3, gamma=gamma, initial=V0
            )
            np.testing.assert_allclose(result.history[i], expected, rtol=0, atol=1e-10)


@pytest.mark.parametrize("n", [2, 3, 8, 40])
@pytest.mark.parametrize("gamma, max_steps", [(1.0, None), (0.9, 20)])
def test_n_step_td_is_the_book_algorithm(n, gamma, max_steps):
    mdp = walk19()
    pi = rl.policy.uniform(mdp)
    V0 = start_values(mdp, 3)
    episodes = replay(mdp, pi, episodes=4, runs=4, seed=7, max_steps=max_steps)
    result = rl.td.n_step_prediction(
        mdp,
        pi,
        episodes=4,
        n=n,
        alpha=0.4,
        gamma=gamma,
        initial=V0,
        max_steps=max_steps,
        runs=4,
        rng=7,
    )
    for i in range(4):
        _, expected = ref.n_step_td(
            mdp, pi, episodes=book(episodes[i]), n=n, alpha=0.4, gamma=gamma, initial=V0
        )
        np.testing.assert_allclose(result.history[i], expected, rtol=0, atol=1e-12)


def test_one_step_td_is_td0_bit_for_bit():
    mdp = walk19()
    pi = rl.policy.uniform(mdp)
    common = dict(episodes=20, alpha=0.3, gamma=0.95, initial=0.2, runs=6, max_steps=80, rng=8)
    td0 = rl.td.prediction(mdp, pi, **common)
    np.testing.assert_array_equal(
        rl.td.n_step_prediction(mdp, pi, n=1, **common).history, td0.history
    )
    # true online TD(0) is TD(0) too, up to rounding (its arithmetic differs)
    other = rl.td.true_online_prediction(mdp, pi, lam=0.0, **common)
    np.testing.assert_allclose(other.history, td0.history, rtol=0, atol=1e-12)


def test_the_three_traces_agree_when_no_state_is_revisited_and_differ_otherwise():
    mdp = walk19()
    right = np.tile([0.0, 1.0], (21, 1))  # straight to the right end: never a state twice
    V0 = start_values(mdp, 4)
    runs = {
        trace: rl.td.prediction(
            mdp, right, episodes=3, alpha=0.3, lam=0.9, trace=trace, initial=V0, rng=0
        )
        for trace in rl.td.TRACES
    }
    np.testing.assert_array_equal(runs["accumulating"].V, runs["replacing"].V)
    np.testing.assert_array_equal(runs["accumulating"].V, runs["dutch"].V)
    assert not np.allclose(runs["accumulating"].V, V0)
    walk = {
        trace: rl.td.prediction(
            mdp,
            rl.policy.uniform(mdp),
            episodes=3,
            alpha=0.3,
            lam=0.9,
            trace=trace,
            initial=V0,
            rng=0,
        ).V
        for trace in rl.td.TRACES
    }
    assert not np.allclose(walk["accumulating"], walk["replacing"])
    assert not np.allclose(walk["replacing"], walk["dutch"])


def test_every_method_sees_the_same_episodes_for_the_same_seed():
    mdp = walk19()
    pi = rl.policy.uniform(mdp)
    seen = [METHODS[name](mdp, pi, episodes=5, alpha=0.1, runs=4, rng=11) for name in METHODS]
    seen.append(rl.td.batch_prediction(mdp, pi, episodes=5, alpha=0.01, runs=4, rng=11))
    for result in seen[1:]:
        np.testing.assert_array_equal(result.lengths, seen[0].lengths)
        np.testing.assert_array_equal(result.returns, seen[0].returns)


# ---------------------------------------------------------------------- the book's comparisons
def test_example_6_2_td_beats_constant_alpha_mc_on_the_random_walk():
    mdp = walk5()
    pi, true = rl.policy.uniform(mdp), v_pi(mdp)
    initial = np.where(mdp.terminal, 0.0, 0.5)

    def error(method, **kw):
        result = method(mdp, pi, episodes=100, runs=100, initial=initial, rng=12, **kw)
        return result.rms_error(true, ~mdp.terminal).mean(axis=0)

    td = error(rl.td.prediction, alpha=0.05)
    # constant-alpha MC: V(S_t) <- V(S_t) + alpha [G_t - V(S_t)] at the end of the episode
    mc = {
        a: error(rl.td.lambda_return_prediction, lam=1.0, alpha=a) for a in (0.01, 0.02, 0.03, 0.04)
    }
    best_mc = min(curve[-1] for curve in mc.values())
    assert td[-1] < 0.8 * best_mc
    assert td[0] == pytest.approx(np.sqrt(np.mean((0.5 - true[1:6]) ** 2)))
    assert td[-1] < 0.4 * td[0]


@pytest.mark.slow
def test_figure_6_2_batch_td_is_below_batch_mc():
    mdp = walk5()
    pi, true = rl.policy.uniform(mdp), v_pi(mdp)
    common = dict(
        episodes=100, alpha=0.001, runs=100, rng=13, initial=np.where(mdp.terminal, 0.0, 0.5)
    )
    td = rl.td.batch_prediction(mdp, pi, method="td", **common)
    mc = rl.td.batch_prediction(mdp, pi, method="mc", **common)
    assert td.converged.all() and mc.converged.all()
    td_error = td.rms_error(true, ~mdp.terminal).mean(axis=0)
    mc_error = mc.rms_error(true, ~mdp.terminal).mean(axis=0)
    assert td_error[-1] < 0.8 * mc_error[-1]
    assert np.mean(td_error[20:] < mc_error[20:]) > 0.95
    assert td_error[-1] < 0.06


def test_batch_td_reaches_certainty_equivalence_and_batch_mc_the_sample_averages():
    mdp = walk19()
    pi = rl.policy.uniform(mdp)
    initial = np.where(mdp.terminal, 0.0, np.linspace(-0.5, 0.5, 21))
    episodes = replay(mdp, pi, episodes=6, runs=3, seed=14)
    common = dict(episodes=6, alpha=0.005, tol=1e-13, gamma=0.9, initial=initial, runs=3, rng=14)
    td = rl.td.batch_prediction(mdp, pi, method="td", **common)
    mc = rl.td.batch_prediction(mdp, pi, method="mc", **common)
    assert td.converged.all() and mc.converged.all()
    for i in range(3):
        for e in (0, 2, 5):
            batch = episodes[i][: e + 1]
            np.testing.assert_allclose(
                td.history[i, e + 1],
                certainty_equivalence(batch, 21, 0.9, initial),
                rtol=0,
                atol=1e-8,
            )
            np.testing.assert_allclose(
                mc.history[i, e + 1], sample_averages(batch, 21, 0.9, initial), rtol=0, atol=1e-8
            )


def test_batch_non_convergence_and_divergence_are_data():
    mdp = walk5()
    pi = rl.policy.uniform(mdp)
    capped = rl.td.batch_prediction(
        mdp, pi, episodes=4, alpha=0.001, max_sweeps=5, runs=3, initial=0.5, rng=0
    )
    assert capped.sweeps.shape == capped.converged.shape == (3, 4)
    assert not capped.converged.any() and np.all(capped.sweeps == 5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        wild = rl.td.batch_prediction(mdp, pi, episodes=30, alpha=1.0, max_sweeps=2000, rng=0)
    assert wild.sweeps.shape == (30,) and not wild.converged[-1]
    assert not np.all(np.isfinite(wild.V)) or np.abs(wild.V).max() > 1e3
    assert "converged" in repr(wild)


# ---------------------------------------------------------------------- results, seeds, limits
ALL = dict(METHODS, batch=lambda mdp, pi, **kw: rl.td.batch_prediction(mdp, pi, **kw))


@pytest.mark.parametrize("name", list(ALL))
def test_result_shapes_history_and_seeds(name):
    mdp = walk5()
    pi = rl.policy.uniform(mdp)
    initial = np.linspace(0.0, 0.6, 7)
    many = ALL[name](mdp, pi, episodes=7, alpha=0.02, initial=initial, runs=3, rng=21)
    assert many.V.shape == (3, 7) and many.history.shape == (3, 8, 7)
    assert many.returns.shape == many.lengths.shape == (3, 7)
    start = np.where(mdp.terminal, 0.0, initial)  # V(terminal) = 0 whatever initial says
    np.testing.assert_array_equal(many.history[:, 0], np.broadcast_to(start, (3, 7)))
    assert np.all(many.history[..., mdp.terminal] == 0)
    np.testing.assert_array_equal(many.history[:, -1], many.V)
    assert many.rms_error(v_pi(mdp)).shape == (3, 8)
    again = ALL[name](mdp, pi, episodes=7, alpha=0.02, initial=initial, runs=3, rng=21)
    np.testing.assert_array_equal(again.history, many.history)
    other = ALL[name](mdp, pi, episodes=7, alpha=0.02, initial=initial, runs=3, rng=22)
    assert not np.array_equal(other.history, many.history)
    one = ALL[name](mdp, pi, episodes=7, alpha=0.02, rng=21)
    assert one.V.shape == (7,) and one.history.shape == (8, 7) and one.returns.shape == (7,)
    assert one.rms_error(v_pi(mdp), ~mdp.terminal).shape == (8,)
    assert many.params["alpha"] == 0.02 and many.params["gamma"] == 1.0 and many.seed == 21


def test_truncated_episodes_bootstrap_from_their_last_state():
    mdp = walk19()
    right = np.tile([0.0, 1.0], (21, 1))
    initial = np.linspace(-1.0, 1.0, 21)
    common = dict(episodes=2, alpha=1.0, initial=initial, max_steps=1, rng=0)
    for result in (
        rl.td.prediction(mdp, right, **common),
        rl.td.prediction(mdp, right, lam=0.5, **common),
        rl.td.n_step_prediction(mdp, right, n=3, **common),
        rl.td.lambda_return_prediction(mdp, right, lam=0.5, **common),
        rl.td.true_online_prediction(mdp, right, lam=0.5, **common),
    ):
        assert np.all(result.lengths == 1) and np.all(result.returns == 0)
        # one step from 10 to 11, cut: with alpha = 1, V(10) becomes V(11), not 0
        assert result.V[10] == pytest.approx(initial[11])
        start = np.where(mdp.terminal, 0.0, initial)
        np.testing.assert_array_equal(np.delete(result.V, 10), np.delete(start, 10))


@pytest.mark.parametrize(
    "method, kw",
    [
        (rl.td.prediction, dict(lam=1.0)),
        (rl.td.lambda_return_prediction, dict(lam=1.0, summed=True)),
    ],
)
def test_a_divergent_step_size_finishes_with_large_errors_as_data(method, kw):
    mdp = walk19()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warnings either
        result = method(mdp, rl.policy.uniform(mdp), episodes=10, alpha=1.0, runs=10, rng=0, **kw)
    with np.errstate(over="ignore", invalid="ignore"):
        error = result.rms_error(v_pi(mdp), ~mdp.terminal)
    assert np.all(np.isfinite(error[:, 0]))
    assert not np.all(np.isfinite(error)) or np.nanmax(error) > 10


def test_a_gymnasium_environment_is_learned_through_the_same_loop():
    gym = pytest.importorskip("gymnasium")
    env = gym.make("FrozenLake-v1", is_slippery=False)
    pi = np.full((16, 4), 0.25)
    result = rl.td.prediction(env, pi, episodes=5, alpha=0.5, gamma=0.9, max_steps=50, rng=0)
    assert result.history.shape == (6, 16) and np.all(result.lengths <= 50)
    with pytest.raises(ValueError, match="sum to"):
        rl.td.prediction(env, np.full((16, 4), 0.3), episodes=5, alpha=0.5, rng=0)


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "call, error, match",
    [
        (lambda m, p: rl.td.prediction(m, p, episodes=5, alpha=0.0), ValueError, "alpha"),
        (lambda m, p: rl.td.prediction(m, p, episodes=5, alpha=1.5), ValueError, "alpha"),
        (lambda m, p: rl.td.prediction(m, p, episodes=5, alpha=0.1, lam=-0.1), ValueError, "lam"),
        (
            lambda m, p: rl.td.true_online_prediction(m, p, episodes=5, alpha=0.1, lam=1.2),
            ValueError,
            "lam",
        ),
        (
            lambda m, p: rl.td.prediction(m, p, episodes=5, alpha=0.1, lam=0.5, trace="accumulate"),
            ValueError,
            "did you mean 'accumulating'",
        ),
        (lambda m, p: rl.td.n_step_prediction(m, p, episodes=5, n=0, alpha=0.1), ValueError, "n "),
        (
            lambda m, p: rl.td.n_step_prediction(m, p, episodes=5, n=2.5, alpha=0.1),
            TypeError,
            "n must be an integer",
        ),
        (
            lambda m, p: rl.td.batch_prediction(m, p, episodes=5, alpha=0.1, method="tdd"),
            ValueError,
            "did you mean 'td'",
        ),
        (
            lambda m, p: rl.td.batch_prediction(m, p, episodes=5, alpha=0.1, tol=0),
            ValueError,
            "tol",
        ),
        (
            lambda m, p: rl.td.lambda_return_prediction(m, p, episodes=0, lam=0.5, alpha=0.1),
            ValueError,
            "episodes",
        ),
        (lambda m, p: rl.td.prediction(m, p[:, :1], episodes=5, alpha=0.1), ValueError, "shape"),
        (lambda m, p: rl.td.prediction(m, p * 2, episodes=5, alpha=0.1), ValueError, "sum"),
        (
            lambda m, p: rl.td.prediction(m, p, episodes=5, alpha=0.1, initial=np.zeros(3)),
            ValueError,
            "initial",
        ),
        (lambda m, p: rl.td.prediction(m, p, episodes=5, alpha=0.1, runs=0), ValueError, "runs"),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(call, error, match):
    mdp = walk5()
    with pytest.raises(error, match=match):
        call(mdp, rl.policy.uniform(mdp))
