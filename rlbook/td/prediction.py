"""TD prediction: TD(0), TD(lambda), n-step TD, the lambda-return, true online TD(lambda).

Every method evaluates a fixed policy pi, given as an (S, A) array of probabilities, by
playing ``episodes`` episodes in each of ``runs`` independent runs, all in lockstep
(:class:`rlbook.engine.episodes.Episodes`), with one table of state values per run (``V[run, s]``).
The update rule of each method is the few lines inside its loop. Termination is the mask
``~step.terminated`` (V(terminal) = 0), never a branch; an episode cut at ``max_steps`` is
truncated, not terminal, so its last target still bootstraps from V(S_T).

Common random numbers: the only randomness is the policy's action draws and the
simulator's, taken in the same order by every method (one draw of A ~ pi(S) per tick, then
one step), so the same ``rng`` seed gives the same episodes to every method and every
step size. That is what makes a parameter sweep a fair comparison, and what the tests use to
check the equivalences of the notes (offline TD(lambda) = the summed offline lambda-return,
true online TD(lambda) = online lambda-return, n = 1 = TD(0)).

Hyperparameters per run: alpha, lam, gamma and n may each be an array of shape (runs,), one
value per run, so that one call is a whole parameter study (Figures 7.2, 12.3, 12.6, 12.8:
``alpha=np.repeat(alphas, 100), runs=100 * len(alphas)``). The episodes do not depend on them,
so run i of such a call has exactly the numbers of run i of a call with its values alone.

A setting that diverges (a step size too large for n-step TD or TD(lambda)) is not an error:
the values grow to ``inf`` or ``nan`` and are returned as they are, without warnings, so that
a sweep over step sizes runs to the end and its RMS errors show the divergence.

These functions are re-exported by :mod:`rlbook.td`; use them as ``rl.td.prediction``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rlbook._api import takes_per_run
from rlbook._docs import shared_docs
from rlbook._validation import RNGLike, as_column, take_runs
from rlbook.engine.episodes import Transition
from rlbook.engine.learn import same_for_all, weighted_sums
from rlbook.engine.prediction import (
    Entries,
    PredictionLoop,
    apply_in_order,
    backward_sum,
    backward_sum_segments,
    quiet,
)
from rlbook.engine.traces import bump, check_trace
from rlbook.results import PredictionResult


@shared_docs
@takes_per_run("alpha", "lam", "gamma")
def prediction(
    env: Any,
    policy: Any,
    *,
    episodes: int,
    alpha: float | np.ndarray,
    lam: float | np.ndarray = 0.0,
    trace: str = "accumulating",
    offline: bool = False,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> PredictionResult:
    """TD(0) (section 6.1) and TD(lambda) with eligibility traces (section 12.2).

    With A ~ pi(. | S) and V(terminal) = 0, every step

        delta = R + gamma V(S') - V(S)
        V(S) <- V(S) + alpha delta                                   (lam = 0: TD(0))

    and, at lam > 0, the traces of every state decay and S is bumped

        z <- gamma lam z;   z(S) <- z(S) + 1 (accumulating), 1 (replacing),
                            or (1 - alpha) z(S) + 1 (dutch, eq. 12.11)
        V <- V + alpha delta z

    Traces start at 0 in every episode of every run. The dutch trace is the trace of true
    online TD(lambda) (:func:`true_online_prediction`), here used with the plain TD(lambda)
    update. ``offline=True`` keeps V fixed during an episode and adds the sum of its
    increments at its end: with accumulating traces this is exactly the offline
    lambda-return algorithm in its summed form (``lambda_return_prediction(...,
    summed=True)``, sections 12.1-12.2).

    Parameters
    ----------
    {env}
    policy : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    {episodes}
    {alpha}
    lam : float or array of shape (runs,)
        Trace decay lambda in [0, 1]; 0 is TD(0) (no traces kept).
    trace : {"accumulating", "replacing", "dutch"}
        The kind of eligibility trace (used when lam > 0).
    offline : bool
        Apply each episode's summed increments at its end instead of at every step.
    {gamma}
    initial : float or array of shape (S,)
        Initial state values; V is 0 at terminal states.
    {max_steps}
    {runs}
    {rng_episodes}
    {progress}

    Returns
    -------
    PredictionResult
        ``V``, its ``history`` after every episode, per-episode ``returns`` and ``lengths``.

    Examples
    --------
    >>> import rlbook as rl
    >>> walk = rl.envs.make("random-walk")
    >>> result = rl.td.prediction(walk, rl.policy.uniform(walk), episodes=100, alpha=0.1,
    ...                           rng=0)
    >>> result.V.shape, result.history.shape
    ((7,), (101, 7))
    """
    loop = PredictionLoop(
        env,
        policy,
        episodes=episodes,
        gamma=gamma,
        initial=initial,
        max_steps=max_steps,
        runs=runs,
        rng=rng,
        progress=progress,
    )
    alpha, lam = loop.setup.step_size("alpha", alpha), loop.setup.probability("lam", lam)
    trace = check_trace(trace)
    V, gamma = loop.V, loop.gamma
    decay = as_column(gamma * lam)  # gamma lam (of each run), for the rows of z
    z = np.zeros_like(V) if np.any(lam > 0) else None
    step_to = np.zeros_like(V) if offline else V  # where the increments go
    params = {"alpha": alpha, "lam": lam, "trace": trace, "offline": bool(offline)}
    V_at, to_at = Entries(V), Entries(step_to)  # V_at[S] is V[run, S] of every run
    z_at = None if z is None else Entries(z)
    with quiet():
        while loop.running:
            step = loop.step()  # A ~ pi(. | S); take A, observe R, S'
            S, R, S_next = step.s, step.r, step.s_next
            delta = R + gamma * ~step.terminated * V_at[S_next] - V_at[S]  # the TD error
            delta = np.where(step.active, delta, 0.0)
            if z is None or z_at is None:  # TD(0): no traces
                to_at[S] += alpha * delta  # V(S) <- V(S) + alpha delta
            else:
                z *= decay  # z <- gamma lam z
                z_at[S] = bump(z_at[S], trace, alpha)  # z(S) <- bump(z(S)): engine.traces.bump
                step_to += (alpha * delta)[:, None] * z  # V <- V + alpha delta z
                z[step.done] = 0.0  # traces start at 0 in every episode
            if offline and step.done.any():
                V[step.done] += step_to[step.done]
                step_to[step.done] = 0.0
            loop.record(step)
            if loop.compact():  # the finished runs are no longer stepped: cut their state
                V, gamma = loop.V, loop.gamma
                alpha, decay = loop.keep(alpha), loop.keep(decay)
                z = None if z is None else loop.keep(z)
                step_to = loop.keep(step_to) if offline else V
                V_at, to_at = Entries(V), Entries(step_to)
                z_at = None if z is None else Entries(z)
    return loop.result("prediction", params)


@shared_docs
@takes_per_run("n", "alpha", "gamma")
def n_step_prediction(
    env: Any,
    policy: Any,
    *,
    episodes: int,
    n: int | np.ndarray,
    alpha: float | np.ndarray,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> PredictionResult:
    """n-step TD prediction (section 7.1).

    At time t, with tau = t - n + 1 the time whose state is updated,

        G = sum_{i = tau+1}^{min(tau+n, T)} gamma^(i-tau-1) R_i + gamma^n V(S_{tau+n})
        V(S_tau) <- V(S_tau) + alpha [G - V(S_tau)]

    (the last term only if tau + n < T). When an episode ends, the updates still pending for
    tau = T - n + 1 .. T - 1 are made in that order before the run's next episode starts; n = 1
    is TD(0), and n >= the episode's length is constant-alpha Monte Carlo. A truncated episode
    (``max_steps``) bootstraps these last targets from V(S_T) as it is when the episode is cut.

    The states and rewards of the last n steps live in circular buffers of shape (n, runs)
    indexed by the lockstep tick (a tick writes one contiguous row), so the n-step return of
    every run is one matrix-vector product (with gamma = 1, a difference of running sums of
    the rewards); the pending updates of the runs whose episode ended are computed together.
    With n per run the buffers hold the largest n steps, and each run weighs its own last n.

    Parameters
    ----------
    {env}
    policy : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    {episodes}
    n : int or array of int, shape (runs,)
        The number of steps of the return, >= 1.
    {alpha}
    {gamma}
    initial : float or array of shape (S,)
        Initial state values; V is 0 at terminal states.
    {max_steps}
    {runs}
    {rng_episodes}
    {progress}

    Returns
    -------
    PredictionResult
        ``V``, its ``history`` after every episode, per-episode ``returns`` and ``lengths``.

    Examples
    --------
    >>> import rlbook as rl
    >>> walk = rl.envs.make("random-walk", n=19, rewards=(-1.0, 1.0))
    >>> result = rl.td.n_step_prediction(walk, rl.policy.uniform(walk), episodes=10, n=4,
    ...                                  alpha=0.2, runs=3, rng=0)
    >>> result.history.shape
    (3, 11, 21)
    """
    loop = PredictionLoop(
        env,
        policy,
        episodes=episodes,
        gamma=gamma,
        initial=initial,
        max_steps=max_steps,
        runs=runs,
        rng=rng,
        progress=progress,
    )
    n, alpha = loop.setup.count("n", n), loop.setup.step_size("alpha", alpha)
    V, run = loop.V, loop.run
    gamma, n_ = same_for_all(loop.gamma), same_for_all(n)  # shared: one vector of weights
    N = int(np.max(n_))  # the buffers hold the last N steps, N the largest n
    S_buf = np.zeros((N, run.size), dtype=np.int64)  # S_t and R_{t+1} of tick k: row k % N
    R_buf = np.zeros((N, run.size))
    weights, gamma_n = _n_step_weights(gamma, n_, N)
    # With gamma = 1 the sum of the last n rewards is a difference of the episode's running
    # sums P (of R_1 .. R_{t+1}, kept for the last N + 1 ticks): O(1) per run, whatever n.
    undiscounted = np.ndim(gamma) == 0 and gamma == 1
    P, P_buf = np.zeros(run.size), np.zeros((N + 1, run.size))
    params = {"n": n, "alpha": alpha}
    V_at = Entries(V)  # V_at[s] is V[run, s] of every run
    tick = 0
    with quiet():
        while loop.running:
            step = loop.step()
            S_buf[tick % N], R_buf[tick % N] = step.s, step.r
            if undiscounted:
                P = np.where(step.t == 0, 0.0, P) + step.r
                P_buf[tick % (N + 1)] = P
                P_tau = np.where(step.t >= n_, P_buf[(tick - n_) % (N + 1), run], 0.0)
                rewards = P - P_tau  # R_{tau+1} + ... + R_{t+1}
            else:
                start = N - 1 - tick % N  # discount: gamma^(n-1-m) at the slot of age m < n
                rewards = weighted_sums(R_buf.T, weights[..., start : start + N])
            G = rewards + gamma_n * ~step.terminated * V_at[step.s_next]
            s_tau = S_buf[(tick + 1 - n_) % N, run]  # S_tau, tau = t - n + 1
            delta = np.where(step.active & (step.t >= n_ - 1), G - V_at[s_tau], 0.0)
            V_at[s_tau] += alpha * delta  # V(S_tau) <- V(S_tau) + alpha [G - V(S_tau)]
            if N > 1 and step.done.any():
                _n_step_tail(V, step, S_buf, R_buf, tick, gamma, alpha, n_)
            loop.record(step)
            tick += 1
            if loop.compact():  # the finished runs are no longer stepped: cut their state
                V, run, gamma = loop.V, loop.run, same_for_all(loop.gamma)
                V_at = Entries(V)
                alpha, n_, gamma_n = loop.keep(alpha), loop.keep(n_), loop.keep(gamma_n)
                S_buf, R_buf = S_buf[:, loop.kept], R_buf[:, loop.kept]
                P, P_buf = loop.keep(P), P_buf[:, loop.kept]
                weights = loop.keep(weights) if weights.ndim == 2 else weights
    return loop.result("n_step_prediction", params)


def _n_step_weights(gamma: Any, n: Any, N: int) -> tuple[np.ndarray, Any]:
    """The weights of the n-step return over the buffer of the last N rewards, and gamma^n.

    The reward of age m (0 for the newest, at slot k % N on tick k) is weighted
    gamma^(n-1-m) if m < n, else 0. ``W[..., N-1-k % N :][..., :N]`` are the weights of the
    slots 0 .. N-1 on tick k: one vector when every run has the same n and gamma (a scalar
    ``n`` and ``gamma``), else one row per run.
    """
    age = (N - 1 - np.arange(2 * N)) % N  # the age of the reward each column weighs
    n_, gamma_ = as_column(n), as_column(gamma)
    W = np.where(age < n_, gamma_ ** np.maximum(n_ - 1 - age, 0), 0.0)
    return W, gamma**n


def _n_step_tail(
    V: np.ndarray,
    step: Transition,
    S_buf: np.ndarray,
    R_buf: np.ndarray,
    tick: int,
    gamma: Any,
    alpha: Any,
    n: Any,
) -> None:
    """The pending updates of the runs whose episode ended at this tick, tau = T-n+1 .. T-1.

    G_{tau:T} = R_{tau+1} + gamma G_{tau+1:T}, G_{T:T} = V(S_T) (0 if terminal).
    """
    ended = step.done.nonzero()[0]
    T = step.t[ended] + 1
    pending = np.minimum(T, take_runs(n, ended) - 1)  # the last n - 1 steps (all, if fewer)
    width = int(pending.max())  # the most pending updates of any of them
    if width == 0:
        return
    slots = (tick - width + 1 + np.arange(width)) % S_buf.shape[0]  # oldest first
    bootstrap = np.where(step.terminated[ended], 0.0, V[ended, step.s_next[ended]])
    gamma = take_runs(gamma, ended)
    c = R_buf[slots[None, :], ended[:, None]]
    c[:, -1] += gamma * bootstrap
    G = backward_sum(c, as_column(gamma))
    row, col = np.nonzero(np.arange(width) >= width - pending[:, None])  # the pending ones
    apply_in_order(V, ended[row], S_buf[slots[col], ended[row]], G[row, col], alpha)


@shared_docs
@takes_per_run("lam", "alpha", "gamma")
def lambda_return_prediction(
    env: Any,
    policy: Any,
    *,
    episodes: int,
    lam: float | np.ndarray,
    alpha: float | np.ndarray,
    summed: bool = False,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> PredictionResult:
    """The offline lambda-return algorithm (section 12.1), the forward view.

    Offline: V does not change during an episode. At its end, with the lambda-returns of all
    its steps computed from the V of the episode (its start),

        G^lambda_t = R_{t+1} + gamma [(1 - lam) V(S_{t+1}) + lam G^lambda_{t+1}]

    (G^lambda_T = V(S_T): 0 when S_T is terminal, a bootstrap when the episode was cut at
    ``max_steps``), the updates are made for t = 0 .. T-1 in turn, as in the book (12.4):

        V(S_t) <- V(S_t) + alpha [G^lambda_t - V(S_t)]

    With ``summed=True`` the V(S_t) of every update is also the V of the episode's start,
    so the updates simply add up: that is exactly offline TD(lambda) with accumulating
    traces (``prediction(..., offline=True)``). The two differ when a state repeats within
    an episode, by O(alpha^2), and the summed form diverges at smaller step sizes (a state
    seen k times moves by about k alpha times its error). lam = 1 is constant-alpha Monte
    Carlo, lam = 0 offline TD(0).

    Each run keeps its episode in buffers of shape (runs, length), grown as needed; the
    lambda-returns of the runs whose episode ended are computed backwards together.

    Parameters
    ----------
    {env}
    policy : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    {episodes}
    lam : float or array of shape (runs,)
        The lambda of the lambda-return, in [0, 1].
    {alpha}
    summed : bool
        Compute every update from the V of the episode's start and add them (offline TD(lambda)).
    {gamma}
    initial : float or array of shape (S,)
        Initial state values; V is 0 at terminal states.
    {max_steps}
    {runs}
    {rng_episodes}
    {progress}

    Returns
    -------
    PredictionResult
        ``V``, its ``history`` after every episode, per-episode ``returns`` and ``lengths``.

    Examples
    --------
    >>> import rlbook as rl
    >>> walk = rl.envs.make("random-walk")
    >>> result = rl.td.lambda_return_prediction(walk, rl.policy.uniform(walk), episodes=50,
    ...                                         lam=0.8, alpha=0.1, rng=0)
    >>> bool(0 < result.V[3] < 1)
    True
    """
    loop = PredictionLoop(
        env,
        policy,
        episodes=episodes,
        gamma=gamma,
        initial=initial,
        max_steps=max_steps,
        runs=runs,
        rng=rng,
        progress=progress,
    )
    lam, alpha = loop.setup.probability("lam", lam), loop.setup.step_size("alpha", alpha)
    V, run, gamma = loop.V, loop.run, loop.gamma
    S = V.shape[1]
    steps = _EpisodeSteps(run.size)
    params = {"lam": lam, "alpha": alpha}
    with quiet():
        while loop.running:
            step = loop.step()
            steps.store(step)
            if not step.done.any():
                continue
            ended = step.done.nonzero()[0]
            k, s, G = _lambda_returns(V, steps, step, ended, gamma, lam)
            if summed:  # every increment from the V of the episode's start, added together
                increment = take_runs(alpha, ended[k]) * (G - V[ended[k], s])
                V[ended] += np.bincount(k * S + s, increment, minlength=ended.size * S).reshape(
                    -1, S
                )
            else:  # V(S_t) <- V(S_t) + alpha [G^lambda_t - V(S_t)] for t = 0 .. T-1, in turn
                apply_in_order(V, ended[k], s, G, alpha)
            loop.record(step)
            if loop.compact():  # the finished runs are no longer stepped: cut their state
                V, run, gamma = loop.V, loop.run, loop.gamma
                alpha, lam = loop.keep(alpha), loop.keep(lam)
                steps.keep(loop.kept)
    return loop.result("lambda_return_prediction", params)


class _EpisodeSteps:
    """S_t, R_{t+1} and S_{t+1} of every step of each run's current episode.

    They are kept in (runs, length) arrays that double in length when an episode outgrows them.
    """

    KEYS = ("s", "r", "s_next")

    def __init__(self, runs: int):
        self.run = np.arange(runs)
        self.arrays = {
            key: np.zeros((runs, 64), float if key == "r" else np.int64) for key in self.KEYS
        }

    def store(self, step: Transition) -> None:
        """Write S_t, R_{t+1} and S_{t+1} of every run at its column t."""
        if step.t.max() >= self.arrays["r"].shape[1]:
            self.arrays = {
                key: np.concatenate([b, np.zeros_like(b)], axis=1) for key, b in self.arrays.items()
            }
        width = self.arrays["r"].shape[1]
        cell = self.run * width + step.t  # [run, t] in the flat arrays (faster than 2-d indexing)
        for key, b in self.arrays.items():
            b.reshape(-1)[cell] = getattr(step, key)

    def keep(self, slots: np.ndarray | None) -> None:
        """Keep only the runs at ``slots`` (after :meth:`PredictionLoop.compact`)."""
        self.arrays = {key: b[slots] for key, b in self.arrays.items()}
        self.run = np.arange(next(iter(self.arrays.values())).shape[0])

    def at(self, runs: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
        """(S_t, R_{t+1}, S_{t+1}) of step ``t[i]`` of run ``runs[i]``, for every i."""
        cell = runs * self.arrays["r"].shape[1] + t
        return tuple(self.arrays[key].reshape(-1).take(cell) for key in self.KEYS)


def _lambda_returns(
    V: np.ndarray,
    steps: _EpisodeSteps,
    step: Transition,
    ended: np.ndarray,
    gamma: Any,
    lam: Any,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(k, S_t, G^lambda_t) of every step of the episodes that ended at ``step``, in order.

    The steps of episode ``k`` (that of run ``ended[k]``) follow each other, t = 0 .. T-1:
    G^lambda_t = c_t + gamma lam G^lambda_{t+1} with c_t = R_{t+1} + gamma (1 - lam)
    V(S_{t+1}), and G^lambda_T = V(S_T) folded into c_{T-1}. ``gamma`` and ``lam`` are
    numbers, or one per run.
    """
    T = step.t[ended] + 1
    k = np.repeat(np.arange(ended.size), T)  # the episode of each step
    t = np.arange(T.sum()) - np.repeat(np.cumsum(T) - T, T)  # its time in the episode
    left = T[k] - 1 - t  # how many steps of the episode follow it
    run = ended[k]
    s, r, s_next = steps.at(run, t)
    last = left == 0
    v_next = np.where(last & step.terminated[run], 0.0, V[run, s_next])
    gamma, lam = take_runs(gamma, run), take_runs(lam, run)
    c = r + gamma * (1 - lam) * v_next
    c[last] += (gamma * lam * v_next)[last]
    return k, s, backward_sum_segments(c, gamma * lam, left)


@shared_docs
@takes_per_run("lam", "alpha", "gamma")
def true_online_prediction(
    env: Any,
    policy: Any,
    *,
    episodes: int,
    lam: float | np.ndarray,
    alpha: float | np.ndarray,
    gamma: float | np.ndarray | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    runs: int | None = None,
    rng: RNGLike = None,
    progress: bool = False,
) -> PredictionResult:
    """True online TD(lambda) (section 12.5), tabular: x(s) is the one-hot vector of s.

    With V = V(S), V' = V(S') (0 if S' is terminal), and V_old = 0, z = 0 at the start of
    every episode, each step makes

        delta = R + gamma V' - V
        z <- gamma lam z + (1 - alpha gamma lam z(S)) x(S)             (the dutch trace)
        V <- V + alpha (delta + V - V_old) z - alpha (V - V_old) x(S)
        V_old <- V'

    which produces exactly the values of the online lambda-return algorithm (section 12.4)
    at every step, at the cost of TD(lambda).

    Parameters
    ----------
    {env}
    policy : array, shape (S, A)
        The policy pi(a | s) to evaluate.
    {episodes}
    lam : float or array of shape (runs,)
        Trace decay lambda in [0, 1].
    {alpha}
    {gamma}
    initial : float or array of shape (S,)
        Initial state values; V is 0 at terminal states.
    {max_steps}
    {runs}
    {rng_episodes}
    {progress}

    Returns
    -------
    PredictionResult
        ``V``, its ``history`` after every episode, per-episode ``returns`` and ``lengths``.

    Examples
    --------
    >>> import rlbook as rl
    >>> walk = rl.envs.make("random-walk")
    >>> result = rl.td.true_online_prediction(walk, rl.policy.uniform(walk), episodes=20,
    ...                                       lam=0.9, alpha=0.05, runs=2, rng=0)
    >>> result.V.shape
    (2, 7)
    """
    loop = PredictionLoop(
        env,
        policy,
        episodes=episodes,
        gamma=gamma,
        initial=initial,
        max_steps=max_steps,
        runs=runs,
        rng=rng,
        progress=progress,
    )
    lam, alpha = loop.setup.probability("lam", lam), loop.setup.step_size("alpha", alpha)
    V, run, gamma = loop.V, loop.run, loop.gamma
    decay = as_column(gamma * lam)  # gamma lam (of each run), for the rows of z
    z = np.zeros_like(V)
    V_old = np.zeros(run.size)
    params = {"lam": lam, "alpha": alpha}
    V_at, z_at = Entries(V), Entries(z)  # V_at[s] is V[run, s] of every run
    with quiet():
        while loop.running:
            step = loop.step()
            v, v_next = V_at[step.s], np.where(step.terminated, 0.0, V_at[step.s_next])
            delta = step.r + gamma * v_next - v
            z *= decay
            z_at[step.s] = (1.0 - alpha) * z_at[step.s] + 1.0
            V += np.where(step.active, alpha * (delta + v - V_old), 0.0)[:, None] * z
            V_at[step.s] -= np.where(step.active, alpha * (v - V_old), 0.0)
            V_old = np.where(step.done, 0.0, v_next)
            z[step.done] = 0.0
            loop.record(step)
            if loop.compact():  # the finished runs are no longer stepped: cut their state
                V, run, gamma = loop.V, loop.run, loop.gamma
                alpha, decay = loop.keep(alpha), loop.keep(decay)
                z, V_old = loop.keep(z), loop.keep(V_old)
                V_at, z_at = Entries(V), Entries(z)
    return loop.result("true_online_prediction", params)
