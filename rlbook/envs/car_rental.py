"""Jack's car rental (Sutton & Barto, 2nd ed., Example 4.2 and Exercise 4.7)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import scipy.special

from rlbook._validation import check_count, check_gamma, check_real
from rlbook.mdp import FiniteMDP

#: Exercise 4.7: more than this many cars kept overnight at a location need a second lot ...
PARKING_LIMIT = 10
#: ... which costs this much per location and night.
PARKING_COST = 4.0


def car_rental(
    *,
    max_cars: int = 20,
    max_move: int = 5,
    request_means: Sequence[float] = (3, 4),
    return_means: Sequence[float] = (3, 2),
    rent_reward: float = 10.0,
    move_cost: float = 2.0,
    gamma: float = 0.9,
    exercise_4_7: bool = False,
) -> FiniteMDP:
    """Jack's car rental: move cars overnight between two locations (Example 4.2).

    Jack manages two locations of a car rental company. Each day the number of cars
    requested at location i is Poisson with mean ``request_means[i]`` and the number returned
    is Poisson with mean ``return_means[i]``; every car rented earns ``rent_reward``. A
    request finds a car only if one is there, and a returned car can be rented from the next
    day on. Overnight Jack moves up to ``max_move`` cars from one location to the other at
    ``move_cost`` per car. No location holds more than ``max_cars``: cars beyond that, after
    the move or after the returns, go back to the nationwide company and disappear from the
    problem. It is a continuing task with discount ``gamma`` (Sutton & Barto, 2nd ed.,
    section 4.3, Example 4.2 and Figure 4.2).

    Parameters
    ----------
    max_cars : int
        Capacity of each location, >= 1 (20 in the book).
    max_move : int
        Most cars moved in one night, 0..max_cars (5 in the book).
    request_means, return_means : pair of float
        Poisson means (>= 0) of the daily requests and returns at locations 1 and 2.
    rent_reward : float
        Credit per car rented.
    move_cost : float
        Cost per car moved.
    gamma : float
        Discount factor in [0, 1].
    exercise_4_7 : bool
        The variant of Exercise 4.7: one car moved from location 1 to 2 each night is free,
        and a location that keeps more than 10 cars overnight (after the move) pays $4 for a
        second parking lot.

    Returns
    -------
    FiniteMDP
        A state is the number of cars ``(n1, n2)`` at each location at the end of a day
        (labels are those tuples), index ``n1 * (max_cars + 1) + n2``. The grid layout puts
        ``n1`` on the rows and ``n2`` on the columns, so ``mdp.to_grid(V)[n1, n2]`` is the
        value of (n1, n2); drawn with row 0 at the bottom (``origin="lower"``) it is the
        book's Figure 4.2, with location 1 on the vertical axis and location 2 on the
        horizontal one. Action i moves ``i - max_move`` cars from location 1 to location 2
        overnight (negative: from 2 to 1), labels ``"-5"`` .. ``"5"``; it is in A(s) when the
        source location has that many cars. Episodes (for simulation) start uniformly.

    Notes
    -----
    The dynamics are exact: the Poisson distributions are not truncated. A request for at
    least as many cars as a location holds rents all of them, and returns that would bring a
    location over capacity fill it, so the tail masses P(X >= k) enter exactly.

    The joint outcomes (s', r) of one state-action pair number up to about 441 * 41, about
    87 million in all, too many to store. Each pair therefore keeps one outcome per next state
    s', whose reward is the conditional mean E[r | s, a, s']. That leaves p(s' | s, a), the
    expected reward r(s, a) and every expected one-step target r + gamma v(s') unchanged, so
    dynamic programming and the expectations of TD targets are those of the full game. Only
    the simulator differs: its rewards have the right conditional mean but less variance than
    the real game's, and they need not be whole multiples of ``rent_reward``.

    Examples
    --------
    >>> import rlbook as rl
    >>> mdp = rl.envs.make("car-rental")
    >>> mdp.n_states, mdp.action_labels[0], mdp.grid_shape
    (441, '-5', (21, 21))
    >>> s = mdp.state_index((3, 0))
    >>> [mdp.action_labels[a] for a in range(mdp.n_actions) if mdp.allowed[s, a]]
    ['0', '1', '2', '3']
    """
    N = check_count("max_cars", max_cars)
    M = check_count("max_move", max_move, minimum=0)
    if M > N:
        raise ValueError(f"max_move must be at most max_cars = {N}, got {M}")
    requests = _means("request_means", request_means)
    returns = _means("return_means", return_means)
    rent_reward = check_real("rent_reward", rent_reward)
    move_cost = check_real("move_cost", move_cost)
    gamma = check_gamma(gamma)
    if not isinstance(exercise_4_7, (bool, np.bool_)):
        raise TypeError(f"exercise_4_7 must be True or False, got {exercise_4_7!r}")

    n = N + 1
    S, A = n * n, 2 * M + 1
    n1, n2 = np.divmod(np.arange(S), n)
    move = np.arange(-M, M + 1)
    allowed = (move[None, :] <= n1[:, None]) & (-move[None, :] <= n2[:, None])

    s, a = np.nonzero(allowed)
    moved = move[a]
    m1 = np.minimum(n1[s] - moved, N)  # cars at each location the next morning
    m2 = np.minimum(n2[s] + moved, N)
    if exercise_4_7:
        paid = np.where(moved > 0, moved - 1, -moved)
        parking = PARKING_COST * ((m1 > PARKING_LIMIT).astype(float) + (m2 > PARKING_LIMIT))
        cost = move_cost * paid + parking
    else:
        cost = move_cost * np.abs(moved)

    P1, E1 = _location_day(N, *requests[:1], *returns[:1])
    P2, E2 = _location_day(N, *requests[1:], *returns[1:])
    # One outcome per next state (f1, f2), index f1 * n + f2: the pair's rows come out sorted.
    prob = (P1[m1][:, :, None] * P2[m2][:, None, :]).reshape(-1, S)
    reward = rent_reward * (E1[m1][:, :, None] + E2[m2][:, None, :]).reshape(-1, S)
    reward -= cost[:, None]
    counts = np.where(allowed.ravel(), S, 0)
    indptr = np.concatenate([[0], np.cumsum(counts)])
    next_state = np.tile(np.arange(S), s.size)

    return FiniteMDP.from_outcomes(
        S,
        A,
        indptr,
        next_state,
        prob.ravel(),
        reward.ravel(),
        gamma=gamma,
        allowed=allowed,
        state_labels=list(zip(n1.tolist(), n2.tolist(), strict=True)),
        action_labels=[str(m) for m in move],
        grid_shape=(n, n),
        grid_cells=np.stack([n1, n2], axis=1),
        name="car-rental",
    )


def _means(name: str, values: Any) -> tuple[float, float]:
    try:
        pair = tuple(values)
    except TypeError:
        raise TypeError(f"{name} must be a pair of numbers, got {values!r}") from None
    if len(pair) != 2:
        raise ValueError(f"{name} must give one mean per location (2 numbers), got {pair!r}")
    first, second = (check_real(f"{name}[{i}]", v) for i, v in enumerate(pair))
    for i, mean in enumerate((first, second)):
        if mean < 0:
            raise ValueError(f"{name}[{i}] must be a Poisson mean >= 0, got {mean:g}")
    return first, second


def _location_day(
    max_cars: int, request_mean: float, return_mean: float
) -> tuple[np.ndarray, np.ndarray]:
    """One location's day: p(f | m) and E[rented | m, f], each of shape (N + 1, N + 1).

    ``m`` cars are there in the morning, ``f`` at the end of the day. Rentals are
    min(requests, m); the returns then come in and the count is capped at ``max_cars``.
    """
    n = max_cars + 1
    k = np.arange(n)
    # rent[m, j] = P(j cars rented | m): the Poisson pmf below m, its tail P(X >= m) at m.
    rent = np.where(k[None, :] < k[:, None], _poisson_pmf(k, request_mean)[None, :], 0.0)
    rent[k, k] = _poisson_tail(k, request_mean)
    # back[j, f] = P(f cars at night | j left after renting), the count capped at max_cars.
    gap = k[None, :] - k[:, None]
    back = np.where(gap >= 0, _poisson_pmf(np.abs(gap), return_mean), 0.0)
    back[:, -1] = _poisson_tail(max_cars - k, return_mean)
    # joint[m, j, f] = P(j rented, f at night | m) for j <= m.
    left = np.clip(k[:, None] - k[None, :], 0, None)
    joint = rent[:, :, None] * back[left]
    p = joint.sum(axis=1)
    rented = (joint * k[None, :, None]).sum(axis=1)
    mean = np.divide(rented, p, out=np.zeros_like(p), where=p > 0)
    return p, mean


def _poisson_pmf(k: np.ndarray, mean: float) -> np.ndarray:
    """P(X = k) for X ~ Poisson(mean), k >= 0 (mean 0 gives the point mass at 0)."""
    return np.exp(scipy.special.xlogy(k, mean) - mean - scipy.special.gammaln(k + 1))


def _poisson_tail(k: np.ndarray, mean: float) -> np.ndarray:
    """P(X >= k) for X ~ Poisson(mean), k >= 0, without the rounding of 1 - cdf."""
    return np.where(k > 0, scipy.special.pdtrc(np.maximum(k - 1, 0), mean), 1.0)
