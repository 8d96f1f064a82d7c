"""The gambler's problem (Sutton & Barto, 2nd ed., Example 4.3)."""

from __future__ import annotations

import numpy as np

from rlbook._validation import check_count, check_probability
from rlbook.mdp import FiniteMDP


def gambler(*, ph: float = 0.4, goal: int = 100) -> FiniteMDP:
    """The gambler's problem: stake on coin flips to reach a goal (Example 4.3).

    A gambler with capital s in 1..goal-1 stakes an integer amount on a coin flip: heads,
    with probability ``ph``, wins the stake; tails loses it. The episode ends when the capital
    reaches 0 (ruin) or ``goal`` (success). The reward is +1 on reaching the goal and 0 on
    every other transition, so with gamma = 1 the value v(s) is the probability of reaching
    the goal from s (Sutton & Barto, 2nd ed., section 4.4, Example 4.3 and Figure 4.3).

    Parameters
    ----------
    ph : float
        Probability of heads, in [0, 1]. At ``ph = 0`` or ``1`` one outcome of every bet has
        probability zero and is simply absent from the outcome arrays.
    goal : int
        The capital that ends the game with a win, an integer >= 2.

    Returns
    -------
    FiniteMDP
        States are the capital 0..goal (labels the ints 0..goal); 0 and ``goal`` are
        terminal. Action i is the stake i + 1 (labels ``"1"`` .. ``str(goal - 1)``), and
        A(s) is the stakes 1..min(s, goal - s). gamma = 1; episodes start uniformly at
        random in 1..goal-1.

    Examples
    --------
    >>> import rlbook as rl
    >>> mdp = rl.envs.make("gambler")
    >>> mdp
    FiniteMDP('gambler': 101 states (2 terminal), 99 actions, 5198 outcomes, gamma=1)
    >>> [mdp.action_labels[a] for a in range(mdp.n_actions) if mdp.allowed[3, a]]
    ['1', '2', '3']
    >>> float(mdp.R[50, mdp.action_labels.index("50")])  # stake 50 at 50: wins w.p. 0.4
    0.4
    """
    ph = check_probability("ph", ph)
    goal = check_count("goal", goal, minimum=2)
    S, A = goal + 1, goal - 1
    capital = np.arange(S)[:, None]
    stake = np.arange(1, goal)[None, :]
    allowed = stake <= np.minimum(capital, goal - capital)  # empty rows at 0 and goal

    # Each allowed pair has two outcomes, lose (s - stake) then win (s + stake).
    s, a = np.nonzero(allowed)
    bet = a + 1
    next_state = np.stack([s - bet, s + bet], axis=1).ravel()
    prob = np.tile([1.0 - ph, ph], s.size)
    reward = (next_state == goal).astype(float)
    indptr = np.concatenate([[0], np.cumsum(2 * allowed.ravel())])

    terminal = np.zeros(S, bool)
    terminal[[0, goal]] = True
    return FiniteMDP.from_outcomes(
        S,
        A,
        indptr,
        next_state,
        prob,
        reward,
        gamma=1.0,
        initial=(~terminal) / (S - 2),
        terminal=terminal,
        allowed=allowed,
        state_labels=range(S),
        action_labels=[str(b) for b in range(1, goal)],
        name="gambler",
    )
