"""The fast TD prediction methods (``rl.td``) against the plain ones of ``rlbook.reference.td``.

Both see the very same episodes: with ``runs=None`` a seed gives the reference the episodes
the fast method plays (:func:`rlbook.reference.td.run_episode` draws in the order of the
lockstep loop), and with ``runs=4`` :func:`played` replays the lockstep loop to record each
run's episodes, which the reference then learns from one run at a time.
"""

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


def played(mdp, pi, *, episodes, runs, seed, max_steps=None):
    """The (S, R) episodes of every run of a fast method called with ``rng=seed``: its loop
    draws A ~ pi(S) for every run, then steps every run."""
    rng = np.random.default_rng(seed)
    sim = Episodes(mdp, episodes=episodes, runs=runs, max_steps=max_steps, rng=rng)
    steps = [[[] for _ in range(episodes)] for _ in range(runs)]
    while sim.running:
        t = sim.step(rl.policy.sample(pi, sim.s, rng))
        for i in np.flatnonzero(t.active):
            steps[i][t.episode[i]].append((int(t.s[i]), float(t.r[i]), int(t.s_next[i])))
    return [[(np.array([s for s, _, _ in episode] + [episode[-1][2]]),
              np.array([np.nan] + [r for _, r, _ in episode])) for episode in run]
            for run in steps]  # fmt: skip


# name: (fast method and its keywords, the reference and its keywords)
PAIRS = {
    "td0": (rl.td.prediction, {}, ref.td0, {}),
    **{f"td-lambda-{trace}{'-offline' * offline}": (
        rl.td.prediction, dict(lam=0.7, trace=trace, offline=offline),
        ref.td_lambda, dict(lam=0.7, trace=trace, offline=offline))
       for trace in ("accumulating", "replacing", "dutch") for offline in (False, True)},
    **{f"n-step-{n}": (rl.td.n_step_prediction, dict(n=n), ref.n_step_td, dict(n=n))
       for n in (1, 3, 10)},
    "true-online": (rl.td.true_online_prediction, dict(lam=0.7),
                    ref.true_online_td_lambda, dict(lam=0.7)),
    "true-online-is-online-lambda-return": (rl.td.true_online_prediction, dict(lam=0.7),
                                            ref.online_lambda_return, dict(lam=0.7)),
    "lambda-return": (rl.td.lambda_return_prediction, dict(lam=0.7),
                      ref.offline_lambda_return, dict(lam=0.7)),
    "lambda-return-summed": (rl.td.lambda_return_prediction, dict(lam=0.7, summed=True),
                             ref.offline_lambda_return, dict(lam=0.7, summed=True)),
}  # fmt: skip

# (environment, discount, episode cap): stochastic blackjack too, and cut episodes
SETTINGS = {
    "walk5": (walk5, 1.0, None),
    "walk19-cut": (walk19, 0.9, 25),
    "blackjack": (lambda: rl.envs.make("blackjack"), 1.0, None),
}


@pytest.mark.parametrize("env", ["random-walk", "blackjack", "maximization-bias", "gambler"])
def test_a_seed_gives_run_episode_the_episodes_of_one_fast_run(env):
    mdp = rl.envs.make(env)
    pi = rl.policy.uniform(mdp)
    fast = rl.td.prediction(mdp, pi, episodes=12, alpha=0.1, max_steps=30, rng=5)
    rng = np.random.default_rng(5)
    mine = [ref.run_episode(mdp, pi, rng, max_steps=30) for _ in range(12)]
    np.testing.assert_array_equal(fast.lengths, [len(S) - 1 for S, _ in mine])
    np.testing.assert_array_equal(fast.returns, [R[1:].sum() for _, R in mine])
    (recorded,) = played(mdp, pi, episodes=12, runs=1, seed=5, max_steps=30)
    for (S, R), (S_played, R_played) in zip(mine, recorded, strict=True):
        np.testing.assert_array_equal(S, S_played)
        np.testing.assert_array_equal(R, R_played)
    assert np.all(mdp.terminal[[S[-1] for S, _ in mine]] | (fast.lengths == 30))


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("name", list(PAIRS))
def test_one_fast_run_and_the_reference_agree_at_every_episode(name, setting):
    fast, fast_kw, reference, ref_kw = PAIRS[name]
    make, gamma, max_steps = SETTINGS[setting]
    mdp = make()
    pi = rl.policy.uniform(mdp)
    V0 = np.where(mdp.terminal, 0.0, np.random.default_rng(1).normal(size=mdp.n_states))
    common = dict(episodes=8, alpha=0.3, gamma=gamma, initial=V0, rng=2)
    result = fast(mdp, pi, max_steps=max_steps, **common, **fast_kw)
    V, history = reference(mdp, pi, max_steps=max_steps or 100_000, **common, **ref_kw)
    np.testing.assert_allclose(result.history, history, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(V, history[-1])
    assert not np.allclose(V, V0)


@pytest.mark.parametrize("setting", list(SETTINGS))
@pytest.mark.parametrize("name", list(PAIRS))
def test_every_run_of_a_lockstep_call_is_the_reference_on_its_episodes(name, setting):
    fast, fast_kw, reference, ref_kw = PAIRS[name]
    make, gamma, max_steps = SETTINGS[setting]
    mdp = make()
    pi = rl.policy.uniform(mdp)
    V0 = np.where(mdp.terminal, 0.0, np.random.default_rng(3).normal(size=mdp.n_states))
    common = dict(alpha=0.25, gamma=gamma, initial=V0)
    result = fast(mdp, pi, episodes=6, max_steps=max_steps, runs=4, rng=4, **common, **fast_kw)
    runs = played(mdp, pi, episodes=6, runs=4, seed=4, max_steps=max_steps)
    assert len({tuple(len(S) for S, _ in run) for run in runs}) > 1  # runs end apart
    for i, episodes in enumerate(runs):
        _, history = reference(mdp, pi, episodes=episodes, **common, **ref_kw)
        np.testing.assert_allclose(result.history[i], history, rtol=0, atol=1e-10)


@pytest.mark.parametrize("summed", [False, True])
def test_the_lambda_return_of_an_episode_longer_than_its_first_buffers(summed):
    mdp = walk19()
    pi = rl.policy.uniform(mdp)
    common = dict(episodes=2, alpha=0.1, lam=0.7, summed=summed, gamma=0.95, rng=1)
    result = rl.td.lambda_return_prediction(mdp, pi, **common)
    assert result.lengths[0] > 64  # the fast code's episode buffers start 64 steps long
    _, history = ref.offline_lambda_return(mdp, pi, **common)
    np.testing.assert_allclose(result.history, history, rtol=0, atol=1e-10)


# ---------------------------------------------------------------------- convergence to v_pi
@pytest.fixture(scope="module")
def long_runs():
    """A long run of episodes of each walk, played by the reference from seed 3, and v_pi."""
    walks = {"walk5": (walk5(), 200), "walk19": (walk19(), 50)}
    return {name: (mdp, [ref.run_episode(mdp, rl.policy.uniform(mdp), rng)
                         for rng in [np.random.default_rng(3)] for _ in range(E)], v_pi(mdp))
            for name, (mdp, E) in walks.items()}  # fmt: skip


CONVERGING = {  # name: (fast, reference, keywords, step size on the 5- and the 19-state walk)
    "td0": (rl.td.prediction, ref.td0, {}, (0.05, 0.3)),
    "n-step": (rl.td.n_step_prediction, ref.n_step_td, dict(n=4), (0.05, 0.1)),
    "td-lambda-accumulating": (rl.td.prediction, ref.td_lambda, dict(lam=0.6), (0.05, 0.15)),
    "td-lambda-replacing": (rl.td.prediction, ref.td_lambda, dict(lam=0.6, trace="replacing"),
                            (0.05, 0.15)),
    "td-lambda-dutch": (rl.td.prediction, ref.td_lambda, dict(lam=0.6, trace="dutch"),
                        (0.05, 0.15)),
    "true-online": (rl.td.true_online_prediction, ref.true_online_td_lambda, dict(lam=0.6),
                    (0.05, 0.15)),
}  # fmt: skip


@pytest.mark.parametrize("walk", ["walk5", "walk19"])
@pytest.mark.parametrize("name", list(CONVERGING))
def test_fast_and_reference_converge_to_the_dp_values_of_the_random_walks(name, walk, long_runs):
    """One run each (the fast one with the same seed plays the same episodes): the values
    averaged over the late half of the episodes are near v_pi, and the RMS error falls."""
    fast, reference, kw, alphas = CONVERGING[name]
    mdp, episodes, true = long_runs[walk]
    pi, inside = rl.policy.uniform(mdp), ~mdp.terminal
    alpha, initial = (alphas[0], 0.5) if walk == "walk5" else (alphas[1], 0.0)
    tolerance, ratio = (0.06, 0.35) if walk == "walk5" else (0.12, 0.3)
    _, history = reference(mdp, pi, episodes=episodes, alpha=alpha, initial=initial, **kw)
    result = fast(mdp, pi, episodes=len(episodes), alpha=alpha, initial=initial, rng=3, **kw)
    np.testing.assert_array_equal(result.lengths, [len(S) - 1 for S, _ in episodes])
    half = len(episodes) // 2
    for values in (history, result.history):
        error = np.sqrt(np.mean((values - true)[:, inside] ** 2, axis=1))
        late = values[half:].mean(axis=0)
        assert np.sqrt(np.mean((late - true)[inside] ** 2)) < tolerance
        assert error[half:].mean() < ratio * error[0]


def test_the_references_are_right_in_distribution_on_independent_runs():
    """Mean RMS error over runs: the reference on 60 independent runs, each from its own
    seed, against 1000 lockstep runs of the fast code, within 4 standard errors."""
    mdp = walk5()
    pi, true, inside = rl.policy.uniform(mdp), v_pi(mdp), ~mdp.terminal
    seeds = np.random.SeedSequence(8).spawn(60)
    runs = [[ref.run_episode(mdp, pi, rng) for rng in [np.random.default_rng(seed)]
             for _ in range(10)] for seed in seeds]  # fmt: skip
    for name, (fast, reference, kw, _) in CONVERGING.items():
        common = dict(alpha=0.1, initial=0.5, **kw)
        mine = np.array([reference(mdp, pi, episodes=run, **common)[1] for run in runs])
        theirs = fast(mdp, pi, episodes=10, runs=1000, rng=9, **common).history
        errors = [np.sqrt(np.mean((h - true)[..., inside] ** 2, axis=-1)) for h in (mine, theirs)]
        gap = errors[0].mean(axis=0) - errors[1].mean(axis=0)
        se = np.hypot(*(e.std(axis=0, ddof=1) / np.sqrt(len(e)) for e in errors))
        assert np.all(np.abs(gap) <= 4 * se + 1e-12), name  # after one episode, se = 0
        assert errors[0].mean(axis=0)[-1] < 0.8 * errors[0].mean(axis=0)[0], name
