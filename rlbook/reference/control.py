"""TD control, one run at a time: the boxed algorithms of chapters 6, 7, 12 and 13.

Each function is one box of Sutton & Barto (2nd ed.) written as a loop over the steps of a
single run on the scalar simulator of a :class:`~rlbook.mdp.FiniteMDP`
(``mdp.reset(rng)`` and ``mdp.step(s, a, rng)``). They are the test oracles of the fast,
batched ``rl.td`` functions and share their conventions:

* the behaviour is epsilon-greedy over the allowed actions A(s), greedy ties broken at
  random (:func:`epsilon_greedy`);
* a terminal S' has value 0 in every target;
* an episode cut at ``max_steps`` (a truncation, not a terminal state) still bootstraps from
  its last state;
* ``returns[k]`` is the undiscounted sum of the rewards of episode k.

Every random function takes ``rng`` (None, an int seed or a Generator) and normalises it once
with ``np.random.default_rng``.
"""

from __future__ import annotations

import numpy as np

from rlbook.mdp import FiniteMDP

#: Cap on an episode's length when none is given (``rlbook.engine.episodes.DEFAULT_MAX_STEPS``).
MAX_STEPS = 100_000

RNGLike = int | np.random.Generator | None


# ---------------------------------------------------------------------- choosing actions
def greedy(q: np.ndarray, allowed: np.ndarray, rng: np.random.Generator) -> int:
    """argmax_a q(a) over the allowed actions, ties broken uniformly at random.

    Parameters
    ----------
    q : ndarray, shape (A,)
        Action values of one state.
    allowed : ndarray of bool, shape (A,)
        A(s).
    rng : numpy.random.Generator
        Randomness of the tie-breaking.

    Returns
    -------
    int
        A maximising action.
    """
    q = np.where(allowed, q, -np.inf)
    best = np.flatnonzero(q == q.max())
    return int(best[rng.integers(best.size)])


def epsilon_greedy(
    q: np.ndarray, allowed: np.ndarray, epsilon: float, rng: np.random.Generator
) -> int:
    """A ~ epsilon-greedy(q): with probability epsilon uniform over A(s), else greedy.

    Parameters
    ----------
    q : ndarray, shape (A,)
        Action values of one state.
    allowed : ndarray of bool, shape (A,)
        A(s).
    epsilon : float
        Exploration rate in [0, 1].
    rng : numpy.random.Generator
        Randomness of the choice.

    Returns
    -------
    int
        The action.
    """
    if rng.random() < epsilon:
        actions = np.flatnonzero(allowed)
        return int(actions[rng.integers(actions.size)])
    return greedy(q, allowed, rng)


def expected_value(q: np.ndarray, allowed: np.ndarray, epsilon: float) -> float:
    """sum_a pi(a | s) q(a) for the epsilon-greedy pi of :func:`epsilon_greedy`.

    Parameters
    ----------
    q : ndarray, shape (A,)
        Action values of one state.
    allowed : ndarray of bool, shape (A,)
        A(s).
    epsilon : float
        Exploration rate in [0, 1].

    Returns
    -------
    float
        The expectation; tied greedy actions share the greedy probability 1 - epsilon.
    """
    q = q[allowed]
    pi = np.full(q.size, epsilon / q.size)
    best = q == q.max()
    pi[best] += (1.0 - epsilon) / best.sum()
    return float(pi @ q)


def bump(z_sa: float, trace: str, alpha: float) -> float:
    """The trace z(S, A) of the pair just visited, after the decay z <- gamma lam z.

    Parameters
    ----------
    z_sa : float
        z(S, A) after the decay.
    trace : {"accumulating", "replacing", "dutch"}
        accumulating: z + 1; replacing: 1; dutch: (1 - alpha) z + 1 (eq. 12.11, tabular).
    alpha : float
        Step size (the dutch trace uses it).

    Returns
    -------
    float
        The new z(S, A).
    """
    if trace == "accumulating":
        return z_sa + 1.0
    if trace == "replacing":
        return 1.0
    if trace == "dutch":
        return (1.0 - alpha) * z_sa + 1.0
    raise ValueError(f"trace must be 'accumulating', 'replacing' or 'dutch', got {trace!r}")


def softmax(h: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """pi(a) = exp(h(a)) / sum_b exp(h(b)) over the allowed actions, 0 elsewhere (eq. 13.2).

    Parameters
    ----------
    h : ndarray, shape (A,)
        Action preferences of one state.
    allowed : ndarray of bool, shape (A,)
        A(s).

    Returns
    -------
    ndarray, shape (A,)
        The probabilities.
    """
    e = np.where(allowed, np.exp(h - h[allowed].max()), 0.0)
    pi: np.ndarray = e / e.sum()
    return pi


# ---------------------------------------------------------------------- one-step methods
def sarsa(
    mdp: FiniteMDP,
    *,
    episodes: int,
    alpha: float,
    epsilon: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Sarsa, on-policy TD control (section 6.4, boxed).

    Choose A' from S' epsilon-greedily, then

        Q(S, A) <- Q(S, A) + alpha [R + gamma Q(S', A') - Q(S, A)]

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    alpha : float
        Step size.
    epsilon : float
        Exploration rate.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S, A)
        Initial Q.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    Q : ndarray, shape (S, A)
        The action values after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.

    Examples
    --------
    >>> import rlbook as rl
    >>> from rlbook.reference import control as ref
    >>> Q, returns = ref.sarsa(rl.envs.make("gridworld"), episodes=20, alpha=0.5,
    ...                        epsilon=0.1, rng=0)
    >>> Q.shape, returns.shape
    ((16, 4), (20,))
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    Q = np.zeros((mdp.n_states, mdp.n_actions)) + initial
    returns = np.zeros(episodes)
    for episode in range(episodes):
        s = mdp.reset(rng)
        a = epsilon_greedy(Q[s], mdp.allowed[s], epsilon, rng)
        for _ in range(max_steps):
            s_next, r, terminated = mdp.step(s, a, rng)
            a_next = epsilon_greedy(Q[s_next], mdp.allowed[s_next], epsilon, rng)
            target = r + (0.0 if terminated else gamma * Q[s_next, a_next])
            Q[s, a] += alpha * (target - Q[s, a])
            returns[episode] += r
            if terminated:
                break
            s, a = s_next, a_next
    return Q, returns


def q_learning(
    mdp: FiniteMDP,
    *,
    episodes: int,
    alpha: float,
    epsilon: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Q-learning, off-policy TD control (section 6.5, boxed).

    Choose A from S epsilon-greedily, take it, then

        Q(S, A) <- Q(S, A) + alpha [R + gamma max_a Q(S', a) - Q(S, A)]

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    alpha : float
        Step size.
    epsilon : float
        Exploration rate of the behaviour.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S, A)
        Initial Q.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    Q : ndarray, shape (S, A)
        The action values after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    Q = np.zeros((mdp.n_states, mdp.n_actions)) + initial
    returns = np.zeros(episodes)
    for episode in range(episodes):
        s = mdp.reset(rng)
        for _ in range(max_steps):
            a = epsilon_greedy(Q[s], mdp.allowed[s], epsilon, rng)
            s_next, r, terminated = mdp.step(s, a, rng)
            target = r + (0.0 if terminated else gamma * Q[s_next, mdp.allowed[s_next]].max())
            Q[s, a] += alpha * (target - Q[s, a])
            returns[episode] += r
            if terminated:
                break
            s = s_next
    return Q, returns


def expected_sarsa(
    mdp: FiniteMDP,
    *,
    episodes: int,
    alpha: float,
    epsilon: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Expected Sarsa (section 6.6), behaving and targeting the epsilon-greedy policy pi.

        Q(S, A) <- Q(S, A) + alpha [R + gamma sum_a pi(a | S') Q(S', a) - Q(S, A)]

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    alpha : float
        Step size.
    epsilon : float
        Exploration rate of the behaviour and of the target policy.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S, A)
        Initial Q.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    Q : ndarray, shape (S, A)
        The action values after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    Q = np.zeros((mdp.n_states, mdp.n_actions)) + initial
    returns = np.zeros(episodes)
    for episode in range(episodes):
        s = mdp.reset(rng)
        for _ in range(max_steps):
            a = epsilon_greedy(Q[s], mdp.allowed[s], epsilon, rng)
            s_next, r, terminated = mdp.step(s, a, rng)
            v_next = expected_value(Q[s_next], mdp.allowed[s_next], epsilon)
            target = r + (0.0 if terminated else gamma * v_next)
            Q[s, a] += alpha * (target - Q[s, a])
            returns[episode] += r
            if terminated:
                break
            s = s_next
    return Q, returns


def double_q_learning(
    mdp: FiniteMDP,
    *,
    episodes: int,
    alpha: float,
    epsilon: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Double Q-learning (section 6.7, boxed).

    Choose A epsilon-greedily in Q1 + Q2, take it, then with probability 1/2

        Q1(S, A) <- Q1(S, A) + alpha [R + gamma Q2(S', argmax_a Q1(S', a)) - Q1(S, A)]

    and otherwise the same with Q1 and Q2 swapped.

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    alpha : float
        Step size.
    epsilon : float
        Exploration rate of the behaviour.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S, A)
        Initial values of both tables.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    Q1, Q2 : ndarray, shape (S, A)
        The two estimates after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    Q1 = np.zeros((mdp.n_states, mdp.n_actions)) + initial
    Q2 = Q1.copy()
    returns = np.zeros(episodes)
    for episode in range(episodes):
        s = mdp.reset(rng)
        for _ in range(max_steps):
            a = epsilon_greedy(Q1[s] + Q2[s], mdp.allowed[s], epsilon, rng)
            s_next, r, terminated = mdp.step(s, a, rng)
            one, two = (Q1, Q2) if rng.random() < 0.5 else (Q2, Q1)  # which one learns
            a_star = greedy(one[s_next], mdp.allowed[s_next], rng)
            target = r + (0.0 if terminated else gamma * two[s_next, a_star])
            one[s, a] += alpha * (target - one[s, a])
            returns[episode] += r
            if terminated:
                break
            s = s_next
    return Q1, Q2, returns


# ---------------------------------------------------------------------- n-step Sarsa
def n_step_sarsa(
    mdp: FiniteMDP,
    *,
    episodes: int,
    n: int,
    alpha: float,
    epsilon: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray]:
    """n-step Sarsa (section 7.2, boxed), storing S_t, A_t and R_t by their time index.

    At time t, with tau = t - n + 1 the time whose estimate is updated,

        G <- sum_{i=tau+1}^{min(tau+n, T)} gamma^(i-tau-1) R_i
        if tau + n < T:  G <- G + gamma^n Q(S_{tau+n}, A_{tau+n})
        Q(S_tau, A_tau) <- Q(S_tau, A_tau) + alpha [G - Q(S_tau, A_tau)]

    until tau = T - 1. An episode truncated at T = ``max_steps`` adds
    gamma^(T-tau) Q(S_T, A_T) to the returns that reach T.

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    n : int
        Number of steps of the return, >= 1.
    alpha : float
        Step size.
    epsilon : float
        Exploration rate.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S, A)
        Initial Q.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    Q : ndarray, shape (S, A)
        The action values after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    Q = np.zeros((mdp.n_states, mdp.n_actions)) + initial
    returns = np.zeros(episodes)
    for episode in range(episodes):
        S = [mdp.reset(rng)]
        A = [epsilon_greedy(Q[S[0]], mdp.allowed[S[0]], epsilon, rng)]
        R: list[float] = [0.0]  # R_{t+1} is R[t + 1]
        T, truncated, t = np.inf, False, 0
        while True:
            if t < T:
                s_next, r, terminated = mdp.step(S[t], A[t], rng)
                S.append(s_next)
                R.append(float(r))
                if terminated or t + 1 == max_steps:
                    T, truncated = t + 1, not terminated
                if not terminated:
                    A.append(epsilon_greedy(Q[s_next], mdp.allowed[s_next], epsilon, rng))
            tau = t - n + 1
            if tau >= 0:
                end = int(min(tau + n, T))  # T is infinite until the episode ends
                G = sum(gamma ** (i - tau - 1) * R[i] for i in range(tau + 1, end + 1))
                if tau + n < T:
                    G += gamma**n * Q[S[tau + n], A[tau + n]]
                elif truncated:
                    G += gamma ** (T - tau) * Q[S[int(T)], A[int(T)]]
                Q[S[tau], A[tau]] += alpha * (G - Q[S[tau], A[tau]])
            if tau == T - 1:
                break
            t += 1
        returns[episode] = sum(R)
    return Q, returns


# ---------------------------------------------------------------------- eligibility traces
def sarsa_lambda(
    mdp: FiniteMDP,
    *,
    episodes: int,
    alpha: float,
    epsilon: float,
    lam: float,
    trace: str = "replacing",
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Sarsa(lambda), tabular (section 12.7, boxed; dutch traces of section 12.6).

    With A' chosen epsilon-greedily at S' and the traces z set to 0 at each episode's start,

        delta = R + gamma Q(S', A') - Q(S, A)
        z <- gamma lam z;   z(S, A) bumped (:func:`bump`)
        Q <- Q + alpha delta z                     (every pair)

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    alpha : float
        Step size.
    epsilon : float
        Exploration rate.
    lam : float
        Trace decay lambda in [0, 1].
    trace : {"replacing", "accumulating", "dutch"}
        The kind of trace.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S, A)
        Initial Q.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    Q : ndarray, shape (S, A)
        The action values after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    Q = np.zeros((mdp.n_states, mdp.n_actions)) + initial
    returns = np.zeros(episodes)
    for episode in range(episodes):
        z = np.zeros_like(Q)
        s = mdp.reset(rng)
        a = epsilon_greedy(Q[s], mdp.allowed[s], epsilon, rng)
        for _ in range(max_steps):
            s_next, r, terminated = mdp.step(s, a, rng)
            a_next = epsilon_greedy(Q[s_next], mdp.allowed[s_next], epsilon, rng)
            delta = r + (0.0 if terminated else gamma * Q[s_next, a_next]) - Q[s, a]
            z *= gamma * lam
            z[s, a] = bump(z[s, a], trace, alpha)
            Q += alpha * delta * z
            returns[episode] += r
            if terminated:
                break
            s, a = s_next, a_next
    return Q, returns


def q_lambda(
    mdp: FiniteMDP,
    *,
    episodes: int,
    alpha: float,
    epsilon: float,
    lam: float,
    trace: str = "replacing",
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Watkins's Q(lambda), tabular (section 12.10): Q-learning with traces cut at exploration.

    Choose A from S epsilon-greedily; if it is not greedy (Q(S, A) < max_a Q(S, a)), set
    z <- 0: the greedy target policy stops following the behaviour here. Then, with the
    traces set to 0 at each episode's start,

        delta = R + gamma max_a Q(S', a) - Q(S, A)
        z <- gamma lam z;   z(S, A) bumped (:func:`bump`)
        Q <- Q + alpha delta z                     (every pair)

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    alpha : float
        Step size.
    epsilon : float
        Exploration rate of the behaviour.
    lam : float
        Trace decay lambda in [0, 1].
    trace : {"replacing", "accumulating", "dutch"}
        The kind of trace.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S, A)
        Initial Q.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    Q : ndarray, shape (S, A)
        The action values after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    Q = np.zeros((mdp.n_states, mdp.n_actions)) + initial
    returns = np.zeros(episodes)
    for episode in range(episodes):
        z = np.zeros_like(Q)
        s = mdp.reset(rng)
        for _ in range(max_steps):
            a = epsilon_greedy(Q[s], mdp.allowed[s], epsilon, rng)
            if Q[s, a] < Q[s, mdp.allowed[s]].max():  # exploratory
                z[:] = 0.0
            s_next, r, terminated = mdp.step(s, a, rng)
            target = r + (0.0 if terminated else gamma * Q[s_next, mdp.allowed[s_next]].max())
            delta = target - Q[s, a]
            z *= gamma * lam
            z[s, a] = bump(z[s, a], trace, alpha)
            Q += alpha * delta * z
            returns[episode] += r
            if terminated:
                break
            s = s_next
    return Q, returns


# ---------------------------------------------------------------------- actor-critic
def actor_critic(
    mdp: FiniteMDP,
    *,
    episodes: int,
    alpha_theta: float,
    alpha_w: float,
    gamma: float | None = None,
    initial: float | np.ndarray = 0.0,
    max_steps: int = MAX_STEPS,
    rng: RNGLike = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One-step actor-critic (section 13.5, boxed) with a tabular softmax actor.

    The policy is pi(a | s) = softmax over A(s) of the preferences theta(s, .), which start
    at 0; the critic is a table V (the book's w). With A ~ pi(. | S),

        delta = R + gamma V(S') - V(S)
        V(S) <- V(S) + alpha_w delta                                 (the critic)
        theta(S, a) <- theta(S, a) + alpha_theta delta (1{a = A} - pi(a | S))   (the actor)

    where 1{a = A} - pi(a | S) is the gradient of ln pi(A | S, theta) in theta(S, .). As in
    ``rl.td.actor_critic``, the actor's step has no factor I = gamma^t.

    Parameters
    ----------
    mdp : FiniteMDP
        The task.
    episodes : int
        How many episodes to play.
    alpha_theta : float
        The actor's step size alpha^theta.
    alpha_w : float
        The critic's step size alpha^w.
    gamma : float, optional
        Discount; the MDP's own by default.
    initial : float or ndarray of shape (S,)
        Initial V.
    max_steps : int
        Cap on an episode's length (a truncation).
    rng : None, int or numpy.random.Generator
        The randomness of the run.

    Returns
    -------
    theta : ndarray, shape (S, A)
        The actor's preferences after the last episode.
    V : ndarray, shape (S,)
        The critic's values after the last episode.
    returns : ndarray, shape (episodes,)
        The sum of rewards of every episode.
    """
    rng = np.random.default_rng(rng)
    gamma = mdp.gamma if gamma is None else gamma
    theta = np.zeros((mdp.n_states, mdp.n_actions))
    V = np.zeros(mdp.n_states) + initial
    returns = np.zeros(episodes)
    for episode in range(episodes):
        s = mdp.reset(rng)
        for _ in range(max_steps):
            pi = softmax(theta[s], mdp.allowed[s])
            a = int(rng.choice(mdp.n_actions, p=pi))
            s_next, r, terminated = mdp.step(s, a, rng)
            delta = r + (0.0 if terminated else gamma * V[s_next]) - V[s]
            V[s] += alpha_w * delta
            grad_ln_pi = -pi
            grad_ln_pi[a] += 1.0
            theta[s] += alpha_theta * delta * grad_ln_pi
            returns[episode] += r
            if terminated:
                break
            s = s_next
    return theta, V, returns
