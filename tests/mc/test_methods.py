"""Monte Carlo methods (chapter 5): convergence to the exact values of DP, the book's
blackjack results, importance sampling, and an independent recount of every average."""

import contextlib

import numpy as np
import pytest

import rlbook as rl
from rlbook.mc import _checks as _mc_checks

#: The value of blackjack state (13, 2, usable ace) under "stick only on 20 or 21" as the book
#: gives it (section 5.5, from 100 million episodes).
BOOK_13_2_USABLE = -0.27726


def stick_on_20(mdp):
    """The policy of Figure 5.1: stick on 20 or 21, hit otherwise (naturals stick)."""
    pi = np.zeros((mdp.n_states, 2))
    for s, label in enumerate(mdp.state_labels):
        sticks = not (isinstance(label, tuple) and len(label) == 3) or label[0] >= 20
        pi[s, 0 if sticks else 1] = 1.0
    return pi


def one_state_mdp():
    """Example 5.5: left returns to s w.p. 0.9 (reward 0) or ends w.p. 0.1 (reward +1);
    right ends at once with 0."""
    P = np.zeros((2, 2, 2))
    P[0, 0] = [0.9, 0.1]
    P[0, 1] = [0.0, 1.0]
    R = np.zeros((2, 2, 2))
    R[0, 0, 1] = 1.0
    return rl.FiniteMDP.from_arrays(
        P, R, gamma=1.0, initial=[1.0, 0.0], terminal=[False, True], action_labels=("left", "right")
    )


class Recorder:
    """An MDP as a simulator that logs every lockstep step, for recounting by hand."""

    def __init__(self, mdp):
        self.mdp = mdp
        self.log = []

    def __getattr__(self, name):
        return getattr(self.mdp, name)

    def with_initial(self, initial):
        other = Recorder(self.mdp.with_initial(initial))
        other.log = self.log
        return other

    def step(self, s, a, rng):
        out = self.mdp.step(s, a, rng)
        self.log.append((np.array(s), np.array(a), *(np.array(x) for x in out)))
        return out

    def episodes(self, run, count):
        """The first ``count`` complete episodes of ``run`` as lists of (s, a, r)."""
        done, current = [], []
        for s, a, _, r, terminated in self.log:
            current.append((int(s[run]), int(a[run]), float(r[run])))
            if terminated[run]:
                done.append(current)
                current = []
        return done[:count]


def first_visit_returns(episode, gamma, key=lambda s, a: s, first=True):
    """(key, G_t) of the (first) visits of an episode, computed forwards by definition."""
    out, seen = [], set()
    for t, (s, a, _) in enumerate(episode):
        k = key(s, a)
        if first and k in seen:
            continue
        seen.add(k)
        G = sum(gamma**j * r for j, (_, _, r) in enumerate(episode[t:]))
        out.append((k, G, t))
    return out


# ---------------------------------------------------------------------- prediction
@pytest.mark.parametrize("first_visit", [True, False])
def test_prediction_converges_to_v_pi_on_the_random_walk(first_visit):
    walk = rl.envs.make("random-walk")
    pi = rl.policy.uniform(walk)
    v = rl.dp.exact_policy_evaluation(walk, pi).V  # 1/6 .. 5/6
    result = rl.mc.prediction(walk, pi, episodes=200, runs=50, first_visit=first_visit, rng=0)
    np.testing.assert_allclose(result.pooled(), v, atol=0.02)
    error = result.rms_error(v, states=~walk.terminal).mean(axis=0)
    assert error[0] > 0.4 and error[-1] < 0.1 < error[10]


def test_every_visit_counts_more_returns_than_first_visit():
    walk = rl.envs.make("random-walk")
    pi = rl.policy.uniform(walk)
    first = rl.mc.prediction(walk, pi, episodes=50, runs=4, rng=1)
    every = rl.mc.prediction(walk, pi, episodes=50, runs=4, first_visit=False, rng=1)
    assert np.all(every.weights >= first.weights) and np.any(every.weights > first.weights)
    # each episode visits its start state first exactly once
    np.testing.assert_array_equal(first.weights[:, 3], 50)


def test_prediction_on_blackjack_matches_dp_figure_5_1():
    mdp = rl.envs.make("blackjack")
    pi = stick_on_20(mdp)
    v = rl.dp.exact_policy_evaluation(mdp, pi).V
    result = rl.mc.prediction(mdp, pi, episodes=500, runs=1000, rng=1)  # 500,000 episodes
    assert result.history.shape == (1000, 0, mdp.n_states)  # over HISTORY_LIMIT: not kept
    assert result.weights.sum() >= 500_000  # every episode counts at least its first state
    N = result.weights.sum(axis=0)
    often = N > 1000
    assert often.sum() >= 100
    assert np.abs(result.pooled() - v)[often].max() < 0.05
    # Figure 5.1: sticking on 20 or 21 wins, anything lower mostly loses
    s = mdp.state_index((20, 10, False)), mdp.state_index((13, 10, False))
    assert result.pooled()[s[0]] > 0.4 and result.pooled()[s[1]] < -0.4


def test_sample_averages_equal_the_plain_mean_of_recorded_first_visit_returns():
    walk = Recorder(rl.envs.make("random-walk"))
    gamma = 0.9
    for first in (True, False):
        walk.log.clear()
        result = rl.mc.prediction(
            walk,
            rl.policy.uniform(walk.mdp),
            episodes=30,
            runs=3,
            gamma=gamma,
            first_visit=first,
            rng=2,
        )
        for run in range(3):
            returns = {}
            for episode in walk.episodes(run, 30):
                for s, G, _ in first_visit_returns(episode, gamma, first=first):
                    returns.setdefault(s, []).append(G)
            for s in range(walk.n_states):
                seen = returns.get(s, [])
                assert result.weights[run, s] == len(seen)
                expected = np.mean(seen) if seen else 0.0
                assert result.V[run, s] == pytest.approx(expected, abs=1e-12)


def test_constant_alpha_follows_eq_6_1():
    walk = rl.envs.make("random-walk", gamma=0.9)
    right = np.tile([0.0, 1.0], (walk.n_states, 1))  # 3 -> 4 -> 5 -> 6: G = 0.81, 0.9, 1
    alpha = 0.1
    result = rl.mc.prediction(walk, right, episodes=20, alpha=alpha, initial=0.5, rng=0)
    k = np.arange(21)[:, None]
    G = np.array([0.81, 0.9, 1.0])
    # V_k = G + (1 - alpha)^k (V_0 - G): each episode moves V(s) a fraction alpha toward G
    np.testing.assert_allclose(result.history[:, 3:6], G + (1 - alpha) ** k * (0.5 - G))
    assert np.all(result.history[:, [1, 2]] == 0.5)  # never visited
    with pytest.raises(ValueError, match="constant alpha"):
        result.pooled()


def test_constant_alpha_converges_near_v_pi():
    walk = rl.envs.make("random-walk")
    pi = rl.policy.uniform(walk)
    v = rl.dp.exact_policy_evaluation(walk, pi).V
    result = rl.mc.prediction(walk, pi, episodes=300, alpha=0.02, runs=30, rng=3)
    assert np.abs(result.V.mean(axis=0) - v).max() < 0.05


# ---------------------------------------------------------------------- importance sampling
def test_blackjack_state_13_2_usable_has_the_books_value():
    mdp = rl.envs.make("blackjack")
    v = rl.dp.exact_policy_evaluation(mdp, stick_on_20(mdp)).V[mdp.state_index((13, 2, True))]
    # exact: -0.277204; the book's -0.27726 is itself an average of 1e8 sampled returns
    assert v == pytest.approx(-0.277204, abs=1e-6)
    assert v == pytest.approx(BOOK_13_2_USABLE, abs=1e-3)


def test_weighted_importance_sampling_has_lower_error_early_figure_5_3():
    mdp = rl.envs.make("blackjack")
    start = (13, 2, True)
    pi = stick_on_20(mdp)
    v = rl.dp.exact_policy_evaluation(mdp, pi).V[mdp.state_index(start)]
    game = mdp.with_initial(start)
    b = rl.policy.uniform(mdp)
    mse, final = {}, {}
    for weighted in (True, False):
        result = rl.mc.off_policy_prediction(
            game, pi, b, episodes=1000, runs=100, weighted=weighted, history=[start], rng=4
        )
        estimate = result.history[:, :, 0]
        assert result.history.shape == (100, 1001, 1)
        mse[weighted] = ((estimate - v) ** 2).mean(axis=0)
        final[weighted] = estimate[:, -1]
    assert mse[True][1:101].mean() < 0.6 * mse[False][1:101].mean()
    assert mse[False][1] > 2.0  # ordinary IS: one lucky episode weighs 2^T
    for weighted in (True, False):
        assert mse[weighted][-1] < 0.03
        assert abs(final[weighted].mean() - v) < 4 * final[weighted].std() / 10 + 1e-3


def test_infinite_variance_example_5_5():
    mdp = one_state_mdp()
    target = np.array([[1.0, 0.0], [1.0, 0.0]])  # always left
    b = rl.policy.uniform(mdp)
    assert rl.dp.exact_policy_evaluation(mdp, target).V[0] == pytest.approx(1.0)
    kw = {"episodes": 2000, "runs": 10, "rng": 5}
    weighted = rl.mc.off_policy_prediction(mdp, target, b, weighted=True, **kw)
    ordinary = rl.mc.off_policy_prediction(mdp, target, b, weighted=False, **kw)
    # weighted IS: 0 until the first episode that ends with +1 (all lefts), 1 ever after
    ones = weighted.returns == 1.0
    first = ones.argmax(axis=1) + 1
    after = np.arange(2001)[None, :] >= first[:, None]
    np.testing.assert_array_equal(weighted.history[:, :, 0], np.where(after, 1.0, 0.0))
    # ordinary IS keeps jumping: every run strays far from 1 long after its start
    stray = np.abs(ordinary.history[:, 100:, 0] - 1.0).max(axis=1)
    assert np.all(stray > 0.25)
    assert ordinary.history[:, 100:, 0].max() > 1.5


def test_off_policy_averages_equal_a_recount_of_the_recorded_episodes():
    walk = Recorder(rl.envs.make("random-walk", n=3))
    target = np.tile([0.2, 0.8], (walk.n_states, 1))
    b = rl.policy.uniform(walk.mdp)
    gamma = 0.8
    for weighted in (True, False):
        walk.log.clear()
        result = rl.mc.off_policy_prediction(
            walk, target, b, episodes=40, runs=2, gamma=gamma, weighted=weighted, rng=6
        )
        for run in range(2):
            num, den = np.zeros(walk.n_states), np.zeros(walk.n_states)
            for episode in walk.episodes(run, 40):
                for s, G, t in first_visit_returns(episode, gamma):
                    rho = np.prod([target[x, a] / b[x, a] for x, a, _ in episode[t:]])
                    num[s] += rho * G
                    den[s] += rho if weighted else 1.0
            expected = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
            np.testing.assert_allclose(result.V[run], expected, atol=1e-12)
            np.testing.assert_allclose(result.weights[run], den, atol=1e-9)


def test_pooled_estimate_is_the_estimate_of_all_episodes_together():
    walk = Recorder(rl.envs.make("random-walk"))
    result = rl.mc.prediction(walk, rl.policy.uniform(walk.mdp), episodes=25, runs=4, rng=7)
    returns = {}
    for run in range(4):
        for episode in walk.episodes(run, 25):
            for s, G, _ in first_visit_returns(episode, 1.0):
                returns.setdefault(s, []).append(G)
    for s, seen in returns.items():
        assert result.pooled()[s] == pytest.approx(np.mean(seen), abs=1e-12)


# ---------------------------------------------------------------------- control
def test_exploring_starts_finds_the_optimal_blackjack_policy_figure_5_2():
    mdp = rl.envs.make("blackjack")
    decisions = [
        label for label in mdp.state_labels if isinstance(label, tuple) and len(label) == 3
    ]
    best = rl.dp.value_iteration(mdp).Q[:200]
    optimal = best.argmax(axis=1)
    gap = np.abs(best[:, 0] - best[:, 1])
    result = rl.mc.exploring_starts(mdp, episodes=5000, runs=100, starts=decisions, rng=8)
    greedy = result.Q[:, :200].argmax(axis=2)
    agree = (greedy == optimal).mean(axis=0)  # the fraction of runs with the optimal action
    clear = gap > 0.05
    assert clear.sum() > 180
    assert np.mean(agree[clear] > 0.5) > 0.98  # the runs' majority is optimal nearly everywhere
    assert agree[gap > 0.2].mean() > 0.85
    # no episode starts in a natural or the terminal state: their Q is never updated
    assert np.all(result.Q[:, 200:] == 0.0)


def test_exploring_starts_start_uniformly_in_starts_with_a_random_first_action():
    walk = Recorder(rl.envs.make("random-walk", gamma=0.9))
    result = rl.mc.exploring_starts(
        walk, episodes=400, starts=[1, 4], runs=2, max_steps=50, rng=1
    )  # a greedy policy can loop: cap the episodes
    first = [
        (s[run], a[run])
        for k, (s, a, _, _, _) in enumerate(walk.log)
        for run in range(2)
        if k == 0 or walk.log[k - 1][4][run]
    ]
    states, actions = np.array(first).T
    assert set(states) == {1, 4}
    assert 0.43 < np.mean(states == 1) < 0.57 and 0.43 < np.mean(actions == 1) < 0.57
    np.testing.assert_array_equal(result.Q[:, 1, 0], 0.0)  # 1 -left-> exit: return 0
    # 4 -right-> 5 -right-> exit: 0.9, once the greedy policy at 5 has settled on "right"
    np.testing.assert_allclose(result.Q[:, 4, 1], 0.9, atol=0.01)
    assert np.all(result.Q[:, 4].argmax(axis=1) == 1)
    with pytest.raises(TypeError, match="needs a FiniteMDP"):
        rl.mc.exploring_starts(walk.mdp.to_gymnasium(), episodes=2)


def test_on_policy_control_improves_the_return():
    grid = rl.envs.make("gridworld")
    result = rl.mc.on_policy_control(grid, episodes=200, epsilon=0.1, runs=20, rng=9)
    assert result.returns[:, :20].mean() < -10
    assert result.returns[:, -20:].mean() > -4
    decaying = rl.mc.on_policy_control(
        grid, episodes=200, epsilon=lambda k: 1 / (1 + k), runs=20, rng=9
    )
    assert decaying.returns[:, -20:].mean() > -4


def test_off_policy_control_learns_the_optimal_policy_of_small_mdps():
    corridor = rl.envs.make("short-corridor")
    best = rl.dp.value_iteration(corridor).Q
    result = rl.mc.off_policy_control(corridor, episodes=300, initial=-20.0, runs=5, rng=10)
    np.testing.assert_allclose(result.Q[:, :3], np.broadcast_to(best[:3], (5, 3, 2)))
    grid = rl.envs.make("gridworld")
    v_star = rl.dp.value_iteration(grid).V
    result = rl.mc.off_policy_control(grid, episodes=300, initial=-1000.0, runs=20, rng=0)
    optimal = 0
    for pi in result.policy:
        # a ValueError: the greedy policy loops (a stale estimate the target never revisits)
        with contextlib.suppress(ValueError):
            optimal += np.allclose(rl.dp.exact_policy_evaluation(grid, pi).V, v_star)
    assert optimal >= 17


def test_off_policy_control_with_an_epsilon_greedy_behaviour_improves():
    grid = rl.envs.make("gridworld")
    result = rl.mc.off_policy_control(
        grid, episodes=300, epsilon=0.3, initial=-1000.0, runs=10, rng=11
    )
    assert result.returns[:, -30:].mean() > result.returns[:, :30].mean() + 5


def test_control_averages_equal_a_recount_of_first_visit_pair_returns():
    walk = Recorder(rl.envs.make("random-walk", gamma=0.9))
    result = rl.mc.on_policy_control(walk, episodes=40, epsilon=0.5, runs=3, rng=15)
    A = walk.n_actions
    for run in range(3):
        returns = {}
        for episode in walk.episodes(run, 40):
            for pair, G, _ in first_visit_returns(episode, 0.9, key=lambda s, a: s * A + a):
                returns.setdefault(pair, []).append(G)
        expected = np.zeros(walk.n_states * A)
        for pair, seen in returns.items():
            expected[pair] = np.mean(seen)
        np.testing.assert_allclose(result.Q[run].ravel(), expected, atol=1e-12)


def test_off_policy_control_is_the_box_of_section_5_7_recounted():
    walk = Recorder(rl.envs.make("random-walk", n=4, gamma=0.9))
    result = rl.mc.off_policy_control(walk, episodes=60, runs=3, rng=14)
    for run in range(3):
        Q, C = np.zeros((walk.n_states, 2)), np.zeros((walk.n_states, 2))
        for episode in walk.episodes(run, 60):
            G, W = 0.0, 1.0
            for s, a, r in reversed(episode):
                G = 0.9 * G + r
                C[s, a] += W
                Q[s, a] += W / C[s, a] * (G - Q[s, a])
                if a != np.argmax(Q[s]):
                    break
                W /= 0.5  # b(a | s) of the uniform behaviour
        np.testing.assert_allclose(result.Q[run], Q, atol=1e-12)
        assert np.any(C > 1)  # long greedy tails were weighted


def test_the_books_initial_zero_blocks_learning_with_costs():
    # Documented pitfall: Q(2, left) = 0 stays above every return, so the target is "left"
    # in state 2 and every episode's tail (which must end with "right") exits at once.
    corridor = rl.envs.make("short-corridor")
    result = rl.mc.off_policy_control(corridor, episodes=300, rng=0)
    assert result.Q[2].tolist() == [0.0, -1.0]


# ---------------------------------------------------------------------- conventions
def methods():
    walk = rl.envs.make("random-walk", gamma=0.9)
    pi = rl.policy.uniform(walk)
    return {
        "prediction": lambda **kw: rl.mc.prediction(walk, pi, **kw),
        "off_policy_prediction": lambda **kw: rl.mc.off_policy_prediction(
            walk, np.tile([0.3, 0.7], (7, 1)), pi, **kw
        ),
        "exploring_starts": lambda **kw: rl.mc.exploring_starts(walk, **kw),
        "on_policy_control": lambda **kw: rl.mc.on_policy_control(walk, epsilon=0.2, **kw),
        "off_policy_control": lambda **kw: rl.mc.off_policy_control(walk, **kw),
    }


@pytest.mark.parametrize("name", list(methods()))
def test_same_seed_same_result_and_runs_shapes(name):
    def method(**kw):  # a greedy policy can loop for ever: cap the episodes
        return methods()[name](max_steps=200, **kw)

    a, b = method(episodes=30, runs=3, rng=12), method(episodes=30, runs=3, rng=12)
    c = method(episodes=30, runs=3, rng=13)
    table = "V" if hasattr(a, "history") else "Q"
    np.testing.assert_array_equal(getattr(a, table), getattr(b, table))
    np.testing.assert_array_equal(a.returns, b.returns)
    assert not np.array_equal(a.returns, c.returns)
    one = method(episodes=30, rng=12)
    assert getattr(one, table).shape == getattr(a, table).shape[1:]
    assert one.returns.shape == (30,) and a.returns.shape == (3, 30)
    assert a.seed == 12
    if table == "V":
        assert a.history.shape == (3, 31, 7) and one.history.shape == (31, 7)


def test_history_starts_at_the_initial_values_and_can_be_narrowed():
    walk = rl.envs.make("random-walk")
    pi = rl.policy.uniform(walk)
    result = rl.mc.prediction(walk, pi, episodes=10, runs=2, initial=0.5, rng=0)
    expected = np.where(walk.terminal, 0.0, 0.5)
    np.testing.assert_array_equal(result.history[:, 0], np.broadcast_to(expected, (2, 7)))
    np.testing.assert_array_equal(result.history[:, -1], result.V)
    narrow = rl.mc.prediction(walk, pi, episodes=10, runs=2, initial=0.5, history=[3, 1], rng=0)
    np.testing.assert_array_equal(narrow.history, result.history[:, :, [3, 1]])
    assert rl.mc.prediction(walk, pi, episodes=10, history=False, rng=0).history.shape == (0, 7)


def test_history_is_dropped_beyond_the_limit(monkeypatch):
    walk = rl.envs.make("random-walk")
    monkeypatch.setattr(_mc_checks, "HISTORY_LIMIT", 100)
    result = rl.mc.prediction(walk, rl.policy.uniform(walk), episodes=20, runs=2, rng=0)
    assert result.history.shape == (2, 0, 7)


def test_truncated_episodes_are_not_learned_from():
    walk = rl.envs.make("random-walk")  # from 3, only LLL (G = 0) and RRR (G = 1) end in 3 steps
    result = rl.mc.prediction(walk, rl.policy.uniform(walk), episodes=200, max_steps=3, rng=0)
    cut = result.truncated
    assert np.all(result.lengths == 3) and 100 < cut.sum() < 180  # about 3/4 are cut
    assert result.weights[3] == (~cut).sum()
    assert result.V[3] == pytest.approx(np.mean(result.returns[~cut] == 1.0))
    # a cut episode such as R R L (3, 4, 5, 4) would pull V(4) and V(5) below 1
    assert result.V[4] == 1.0 and result.V[5] == 1.0 and result.V[1] == 0.0
    np.testing.assert_array_equal(np.diff(result.history, axis=0)[cut], 0.0)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda w, pi: rl.mc.prediction(w, pi, episodes=5, alpha=0.0), "alpha"),
        (lambda w, pi: rl.mc.prediction(w, pi, episodes=5, alpha=1.5), "alpha"),
        (lambda w, pi: rl.mc.prediction(w, pi, episodes=0), "episodes"),
        (lambda w, pi: rl.mc.prediction(w, pi * 0.5, episodes=5), "sum to 0.5"),
        (lambda w, pi: rl.mc.prediction(w, pi, episodes=5, history=["x"]), "unknown state"),
        (lambda w, pi: rl.mc.on_policy_control(w, episodes=5, epsilon=1.5), "epsilon"),
        (lambda w, pi: rl.mc.on_policy_control(w, episodes=5, epsilon=-0.1), "epsilon"),
        (lambda w, pi: rl.mc.exploring_starts(w, episodes=5, starts=[0]), "terminal"),
        (lambda w, pi: rl.mc.exploring_starts(w, episodes=5, starts=[]), "at least one"),
        (
            lambda w, pi: rl.mc.off_policy_prediction(
                w, pi, np.tile([1.0, 0.0], (7, 1)), episodes=5
            ),
            "does not cover target",
        ),
        (
            lambda w, pi: rl.mc.off_policy_prediction(w, pi, pi[:, :1], episodes=5),
            "behavior policy must have shape",
        ),
        (
            lambda w, pi: rl.mc.off_policy_control(
                w, episodes=5, behavior=np.tile([1.0, 0.0], (7, 1))
            ),
            "must be soft",
        ),
        (
            lambda w, pi: rl.mc.off_policy_control(w, episodes=5, behavior=pi, epsilon=0.1),
            "not both",
        ),
        (lambda w, pi: rl.mc.off_policy_control(w, episodes=5, epsilon=0.0), "epsilon must be"),
    ],
)
def test_bad_input_is_a_clear_value_error(call, match):
    walk = rl.envs.make("random-walk")
    with pytest.raises(ValueError, match=match):
        call(walk, rl.policy.uniform(walk))


def test_flags_must_be_booleans():
    walk = rl.envs.make("random-walk")
    pi = rl.policy.uniform(walk)
    with pytest.raises(TypeError, match="first_visit must be True or False"):
        rl.mc.prediction(walk, pi, episodes=5, first_visit="yes")
    with pytest.raises(TypeError, match="weighted must be True or False"):
        rl.mc.off_policy_prediction(walk, pi, pi, episodes=5, weighted=1)
