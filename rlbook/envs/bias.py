"""The maximization-bias MDP of Example 6.7 (section 6.7, Figure 6.5)."""

from __future__ import annotations

import numpy as np

from rlbook._validation import check_count, check_positive, check_real
from rlbook.mdp import FiniteMDP

#: The two states that decide, and the terminal state.
STATES = ("A", "B", "end")


def maximization_bias(*, n_actions_b: int = 10, mean: float = -0.1, std: float = 1.0) -> FiniteMDP:
    """The maximization-bias MDP of Example 6.7: from B every action pays N(-0.1, 1).

    Two non-terminal states, A and B. In A, ``right`` ends the episode with reward 0 and
    ``left`` moves to B with reward 0; in B each of ``n_actions_b`` actions ends the episode
    with a reward drawn from N(``mean``, ``std``^2). The reward is sampled exactly, as the
    simulator's Gaussian noise (``reward_std``) on the mean ``mean`` that DP sees, so
    q*(A, left) = ``mean`` < 0 = q*(A, right): going left is a mistake that a maximum over
    noisy estimates makes look good. gamma = 1; every episode starts in A.

    Parameters
    ----------
    n_actions_b : int
        How many actions B has (10 in the book); A has the first two, ``left`` and ``right``.
    mean : float
        The mean reward of B's actions (-0.1 in the book).
    std : float
        Their standard deviation (1 in the book), > 0.

    Returns
    -------
    FiniteMDP
        States ``"A"``, ``"B"``, ``"end"``; actions ``"left"``, ``"right"``, then ``"2"``,
        ``"3"``, ... (the rest of B's actions).

    Examples
    --------
    >>> import rlbook as rl
    >>> mdp = rl.envs.make("maximization-bias")
    >>> int(mdp.allowed[mdp.state_index("A")].sum()), int(mdp.allowed[mdp.state_index("B")].sum())
    (2, 10)
    >>> float(mdp.R[mdp.state_index("B"), 3])
    -0.1
    """
    A = check_count("n_actions_b", n_actions_b, minimum=2)
    mean = check_real("mean", mean)
    std = check_positive("std", std)
    a_state, b_state, end = 0, 1, 2
    # A: left -> B, right -> end, both 0; B: every action -> end with N(mean, std^2).
    pair = np.concatenate([[a_state * A + 0, a_state * A + 1], b_state * A + np.arange(A)])
    next_state = np.concatenate([[b_state, end], np.full(A, end)])
    reward = np.concatenate([[0.0, 0.0], np.full(A, mean)])
    reward_std = np.concatenate([[0.0, 0.0], np.full(A, std)])
    indptr = np.searchsorted(pair, np.arange(3 * A + 1))
    labels = ("left", "right", *(str(a) for a in range(2, A)))
    return FiniteMDP.from_outcomes(
        3,
        A,
        indptr,
        next_state,
        np.ones(pair.size),
        reward,
        gamma=1.0,
        initial=[1.0, 0.0, 0.0],
        terminal=[False, False, True],
        reward_std=reward_std,
        state_labels=STATES,
        action_labels=labels,
        name="maximization-bias",
    )
