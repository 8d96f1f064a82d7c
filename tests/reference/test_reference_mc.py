"""rlbook.mc against the one-episode-at-a-time loops of rlbook.reference.mc.

MC prediction and off-policy control with a fixed behaviour draw their random numbers in the
same order in both (the start state, then per step the action and the outcome), so one seed
gives the same run: the same numbers. Exploring starts draws its starts and greedy ties
differently, so the fast version with ``runs=N`` and N reference runs must agree in
distribution. Both are also checked against dynamic programming: MC prediction against v_pi,
control against the optimal policy.
"""

import numpy as np
import pytest

import rlbook as rl
from rlbook.reference import mc as ref

Z = 4.0  # per statistic, for the comparisons in distribution; the seeds are fixed


def random_mdp(seed: int = 3, S: int = 5, A: int = 3) -> rl.FiniteMDP:
    """A random MDP with stochastic transitions, gamma = 0.9, some actions outside A(s), and
    a terminal state reached with probability 0.3 from every pair; all starts in state 0.
    With seed 3 the best action of every state beats the next by 0.47 or more."""
    rng = np.random.default_rng(seed)
    P = np.concatenate([0.7 * rng.dirichlet(np.ones(S - 1), size=(S, A)),
                        np.full((S, A, 1), 0.3)], axis=2)  # fmt: skip
    allowed = np.ones((S, A), bool)
    allowed[1, 2] = allowed[3, 0] = False
    P[~allowed] = 0.0
    R = rng.normal(size=(S, A, S))
    return rl.FiniteMDP.from_arrays(P, R, gamma=0.9, terminal=np.arange(S) == S - 1,
                                    allowed=allowed, initial=np.eye(S)[0])  # fmt: skip


def ties_and_loop() -> rl.FiniteMDP:
    """A small MDP that shows how ties are broken and which visits count, gamma = 0.9.

    State 0: both actions end the episode with reward 1 (their values tie exactly); state
    1: both actions lead to state 0 with reward 0; state 2 has one action, which earns 1 and
    stays with probability 0.8 (a pair visited many times in one episode).
    """
    P, R = np.zeros((4, 2, 4)), np.zeros((4, 2))
    P[0, :, 3], R[0] = 1.0, 1.0
    P[1, :, 0] = 1.0
    P[2, 0, 2], P[2, 0, 3], R[2, 0] = 0.8, 0.2, 1.0
    allowed = np.array([[True, True], [True, True], [True, False], [True, True]])
    return rl.FiniteMDP.from_arrays(P, R, gamma=0.9, terminal=[False, False, False, True],
                                    allowed=allowed)  # fmt: skip


def blackjack_stick_on_20(mdp: rl.FiniteMDP) -> np.ndarray:
    """The policy of Figure 5.1: stick on 20 or 21, else hit."""
    hit = [isinstance(label, tuple) and label[0] != "natural" and label[0] < 20
           for label in mdp.state_labels]  # fmt: skip
    return np.where(np.array(hit)[:, None], [0.0, 1.0], [1.0, 0.0])


def soft_policy(mdp: rl.FiniteMDP, seed: int) -> np.ndarray:
    """A random policy, b(a | s) > 0 on every action of A(s)."""
    b = (0.1 + np.random.default_rng(seed).random(mdp.allowed.shape)) * mdp.allowed
    return b / b.sum(axis=1, keepdims=True)


# name -> (environment, policy, keywords of both functions)
CASES = {
    "random-walk": lambda: (rl.envs.make("random-walk", gamma=0.9), None, {}),
    "blackjack": lambda: (m := rl.envs.make("blackjack"), blackjack_stick_on_20(m), {}),
    "gridworld-truncated": lambda: (rl.envs.make("gridworld"), None, {"max_steps": 20}),
    "maximization-bias": lambda: (rl.envs.make("maximization-bias"), None, {}),  # noisy R
    "random-mdp": lambda: (m := random_mdp(), soft_policy(m, 1), {}),
}


def case(name: str) -> tuple:
    mdp, pi, keywords = CASES[name]()
    return mdp, rl.policy.uniform(mdp) if pi is None else pi, keywords


# ---------------------------------------------------------------------- the same numbers
@pytest.mark.parametrize("first_visit", [True, False], ids=["first-visit", "every-visit"])
@pytest.mark.parametrize("name", list(CASES))
def test_prediction_same_numbers(name, first_visit):
    mdp, pi, keywords = case(name)
    for seed in (0, 1):
        V = ref.prediction(mdp, pi, episodes=60, first_visit=first_visit, rng=seed, **keywords)
        fast = rl.mc.prediction(mdp, pi, episodes=60, first_visit=first_visit, rng=seed,
                                **keywords)  # fmt: skip
        np.testing.assert_allclose(V, fast.V, rtol=0, atol=1e-12)


@pytest.mark.parametrize("behaviour, initial", [("uniform", -5.0), ("given", 5.0)])
@pytest.mark.parametrize("name", list(CASES))
def test_off_policy_control_same_numbers(name, behaviour, initial):
    """Initial values below every return, and above (where the target takes untried actions)."""
    mdp, _, keywords = case(name)
    b = None if behaviour == "uniform" else soft_policy(mdp, 2)
    for seed in (0, 1):
        Q = ref.off_policy_control(mdp, episodes=60, b=b, initial=initial, rng=seed, **keywords)
        fast = rl.mc.off_policy_control(mdp, episodes=60, behavior=b, initial=initial, rng=seed,
                                        **keywords)  # fmt: skip
        np.testing.assert_allclose(Q, fast.Q, rtol=0, atol=1e-12)


# ---------------------------------------------------------------------- in distribution
def greedy_actions(mdp: rl.FiniteMDP, Q: np.ndarray) -> np.ndarray:
    """argmax_a Q(s, a) over A(s) (ties to the first), for every state of every run."""
    return np.where(mdp.allowed, Q, -np.inf).argmax(axis=-1)


def assert_same_mean(fast: np.ndarray, slow: np.ndarray, what: str) -> None:
    """The means over axis 0 (independent runs) agree within Z standard errors.

    If both are samples of one distribution, the variance of the two samples together
    estimates its variance (also for proportions near 0 or 1, where a small sample may
    show none)."""
    fast, slow = np.asarray(fast, dtype=float), np.asarray(slow, dtype=float)
    variance = np.concatenate([fast, slow]).var(axis=0, ddof=1)
    se = np.sqrt(variance * (1 / len(fast) + 1 / len(slow)))
    diff = fast.mean(axis=0) - slow.mean(axis=0)
    z = np.abs(diff) / np.maximum(se, 1e-12)
    assert np.all(z < Z), f"{what}: fast - reference = {diff.round(3)}, z = {z.round(1)}"


@pytest.mark.parametrize("name, episodes, runs", [("random-mdp", 30, 40),
                                                  ("ties-and-loop", 4, 300)])  # fmt: skip
def test_exploring_starts_in_distribution(name, episodes, runs):
    """After a few episodes, over independent runs: how often each pair has been learned
    about, its value Q(s, a) where it has, and how often each action is the greedy one (the
    random MDP's own start state is always 0: exploring starts must not use it)."""
    mdp = random_mdp() if name == "random-mdp" else ties_and_loop()
    fast = rl.mc.exploring_starts(mdp, episodes=episodes, runs=4000, rng=0).Q
    slow = np.array([ref.exploring_starts(mdp, episodes=episodes, rng=seed)
                     for seed in range(runs)])  # fmt: skip
    for a in range(mdp.n_actions):
        assert_same_mean(greedy_actions(mdp, fast) == a, greedy_actions(mdp, slow) == a,
                         f"greedy action {a}")  # fmt: skip
    assert_same_mean(fast != 0, slow != 0, "learned")  # no return is exactly 0 here
    for s, a in np.argwhere(mdp.allowed & ~mdp.terminal[:, None]):
        f, r = fast[:, s, a], slow[:, s, a]
        if np.count_nonzero(r) > 1:
            assert_same_mean(f[f != 0], r[r != 0], f"Q({s}, {a}) where learned")


# ---------------------------------------------------------------------- against DP
def test_prediction_agrees_with_dp():
    """The average return from each state estimates v_pi: the reference over 10 runs, and the
    fast version pooled over 1000 runs (200,000 blackjack games, Figure 5.1)."""
    walk = rl.envs.make("random-walk", gamma=0.9)
    pi = rl.policy.uniform(walk)
    v = rl.dp.exact_policy_evaluation(walk, pi).V
    V = np.array([ref.prediction(walk, pi, episodes=100, rng=seed) for seed in range(10)])
    se = V.std(axis=0, ddof=1) / np.sqrt(len(V))
    assert np.all(np.abs(V.mean(axis=0) - v) <= 5 * se + 1e-12), (V.mean(axis=0), v)

    blackjack = rl.envs.make("blackjack")
    pi = blackjack_stick_on_20(blackjack)
    v = rl.dp.exact_policy_evaluation(blackjack, pi).V
    fast = rl.mc.prediction(blackjack, pi, episodes=200, runs=1000, rng=0)
    N = fast.weights.sum(axis=0)
    live = ~blackjack.terminal
    assert N[live].min() > 50
    # returns are in [-1, 1]: the standard error of an average of N of them is at most 1/sqrt(N)
    z = np.abs(fast.pooled() - v)[live] * np.sqrt(N[live])
    assert z.max() < Z, blackjack.state_labels[int(np.flatnonzero(live)[z.argmax()])]


def optimal_actions(mdp: rl.FiniteMDP) -> np.ndarray:
    return rl.dp.value_iteration(mdp, tol=1e-12).policy > 0


def test_exploring_starts_finds_an_optimal_policy():
    """The reference on the short corridor (the middle state's actions are switched), from
    values below every return; the fast version on the random MDP, in 100 runs."""
    corridor = rl.envs.make("short-corridor")
    best, live = optimal_actions(corridor), ~corridor.terminal
    for seed in (0, 1):
        Q = ref.exploring_starts(corridor, episodes=200, initial=-20.0, max_steps=100, rng=seed)
        assert best[live, greedy_actions(corridor, Q)[live]].all(), Q
    mdp = random_mdp()
    best, live = optimal_actions(mdp), ~mdp.terminal
    fast = rl.mc.exploring_starts(mdp, episodes=600, runs=100, rng=0).Q
    greedy_is_optimal = best[live, greedy_actions(mdp, fast)[:, live]]  # (runs, live states)
    assert greedy_is_optimal.mean(axis=0).min() >= 0.9


@pytest.mark.parametrize("name", ["random-walk", "short-corridor"])
def test_off_policy_control_finds_an_optimal_policy(name):
    """From the uniformly random behaviour, with initial values below every return (see
    rl.mc.off_policy_control); the fast version gives the same numbers (tested above)."""
    mdp = rl.envs.make(name, gamma=0.9) if name == "random-walk" else rl.envs.make(name)
    best, live = optimal_actions(mdp), ~mdp.terminal
    for seed in (0, 1):
        Q = ref.off_policy_control(mdp, episodes=200, initial=-20.0, rng=seed)
        assert best[live, greedy_actions(mdp, Q)[live]].all(), greedy_actions(mdp, Q)
