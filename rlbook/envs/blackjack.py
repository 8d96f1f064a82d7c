"""Blackjack as an exact finite MDP (Sutton & Barto, 2nd ed., Example 5.1)."""

from __future__ import annotations

from collections.abc import Hashable

import numpy as np

from rlbook.mdp import FiniteMDP

#: Probability of drawing a card of value 1 (ace) .. 10 from the infinite deck.
CARD_PROBS = (1 / 13,) * 9 + (4 / 13,)
#: The dealer hits below this sum and sticks on it or above, soft 17 included.
DEALER_STICKS = 17
#: Player sums below this are hit automatically: no card can bust them.
PLAYER_MIN = 12
STICK, HIT = 0, 1

_HARD = 32  # hard totals 0..31 (an ace counted as 1); a hand that still draws is at most 16


def blackjack() -> FiniteMDP:
    """Blackjack against a dealer who sticks on 17 or more, infinite deck (Example 5.1).

    The player's state is (current sum 12..21, dealer's showing card 1..10 with 1 = ace,
    whether the player holds a usable ace, one counted as 11). The player hits (takes a
    card) or sticks; a usable ace falls back to 1 rather than let the sum go over 21, and a
    sum over 21 is a bust, reward -1. On sticking the dealer turns over the hidden card and
    hits until the sum is 17 or more, counting an ace as 11 whenever that does not bust, and
    sticking on a soft 17 too ("sticks on any sum of 17 or greater"). The dealer busting, or
    ending lower, gives +1; equal sums 0; a higher dealer sum -1. gamma = 1 (Sutton & Barto,
    2nd ed., section 5.1, Example 5.1 and Figures 5.1, 5.2).

    Cards are drawn from an infinite deck (with replacement): each of 1..9 with probability
    1/13 and a ten-valued card with probability 4/13, so the dealer's final sum has an exact
    distribution given the showing card, computed here by dynamic programming over the
    dealer's hand rather than by sampling.

    Returns
    -------
    FiniteMDP
        211 states:

        * indices 0..199, labels ``(sum, dealer, usable)`` such as ``(13, 1, False)``: the
          200 decision states of the book;
        * indices 200..209, labels ``("natural", dealer)``: the player was dealt a natural
          (an ace and a ten-card). Both actions end the game at once with the book's payoff,
          +1 unless the dealer also has a natural, then 0. These states are reached only
          from the deal, so they keep the ordinary ``(21, dealer, True)`` states, where the
          game goes on, free of the natural's payoff;
        * index 210, label ``"end"``: the one terminal state. Every game ends there; its
          result, +1, 0 or -1, is the reward of the transition into it.

        Actions are ``("stick", "hit")``. Episodes start from the deal: two player cards and
        the dealer's showing card, all independent, with player sums below 12 hit
        automatically (as in the book), so ``initial`` is the exact distribution of the
        first state the player decides in. The grid layout (20 x 10) draws the decision
        states as the book's figures do when row 0 is on top: rows 0..9 the usable-ace
        panel and rows 10..19 the no-usable-ace panel, each with the sum from 21 (top) down
        to 12, and columns dealer showing ace, 2, ..., 10.

    Notes
    -----
    Only a natural of the player is special: a dealer's natural against a player who has
    none is an ordinary dealer 21, which ties a player's 21 (as in the book's simulation and
    in ``gymnasium``'s ``Blackjack-v1`` with ``sab=True``).

    Examples
    --------
    >>> import rlbook as rl
    >>> mdp = rl.envs.make("blackjack")
    >>> mdp
    FiniteMDP('blackjack': 211 states (1 terminal), 2 actions, 2056 outcomes, gamma=1)
    >>> s = mdp.state_index((20, 10, False))
    >>> round(float(mdp.R[s, mdp.action_labels.index("stick")]), 4)
    0.435
    """
    shows = np.arange(1, 11)
    # index = 100 * usable + 10 * (sum - 12) + (dealer - 1), then the naturals, then "end"
    grids = np.meshgrid([0, 1], np.arange(PLAYER_MIN, 22), shows, indexing="ij")
    usable, player, shown = (g.ravel() for g in grids)
    n_play = player.size
    end = n_play + 10
    S = end + 1

    # Every row is padded to 10 outcomes (into "end" with probability 0, then dropped).
    next_state = np.full((n_play + 10, 2, 10), end)
    prob = np.zeros((n_play + 10, 2, 10))
    reward = np.zeros((n_play + 10, 2, 10))
    prob[:n_play, STICK, :3] = _stick(player, shown)
    reward[:n_play, STICK, :3] = [-1.0, 0.0, 1.0]
    next_state[:n_play, HIT], prob[:n_play, HIT], reward[:n_play, HIT] = _hit(
        player, shown, usable, end
    )
    prob[n_play:, :, :2] = _natural()[:, None, :]
    reward[n_play:, :, :2] = [0.0, 1.0]
    K = next_state.size
    indptr = np.concatenate([np.arange(0, K + 1, 10), [K, K]])  # "end" has no outcomes

    initial = np.zeros(S)
    initial[:n_play], initial[n_play:end] = _deal()
    terminal = np.zeros(S, bool)
    terminal[end] = True
    labels: list[Hashable] = [
        (int(t), int(s), bool(u)) for u, t, s in zip(usable, player, shown, strict=True)
    ]
    labels += [("natural", int(s)) for s in shows] + ["end"]
    cells = np.full((S, 2), -1)
    cells[:n_play, 0] = 10 * (1 - usable) + 21 - player
    cells[:n_play, 1] = shown - 1
    return FiniteMDP.from_outcomes(
        S,
        2,
        indptr,
        next_state.ravel(),
        prob.ravel(),
        reward.ravel(),
        gamma=1.0,
        initial=initial,
        terminal=terminal,
        state_labels=labels,
        action_labels=("stick", "hit"),
        grid_shape=(20, 10),
        grid_cells=cells,
        name="blackjack",
    )


def _index(total: np.ndarray, shown: np.ndarray, usable: np.ndarray) -> np.ndarray:
    """The index of decision state (total, shown, usable)."""
    return 100 * usable + 10 * (total - PLAYER_MIN) + shown - 1


def _stick(player: np.ndarray, shown: np.ndarray) -> np.ndarray:
    """P(lose), P(draw), P(win) on sticking with sum ``player`` against ``shown``: (n, 3)."""
    dealer = dealer_final()[shown - 1]
    ends, bust = dealer[:, :-1], dealer[:, -1]
    final = np.arange(DEALER_STICKS, 22)[None, :]
    mine = player[:, None]
    lose = (ends * (final > mine)).sum(axis=1)
    draw = (ends * (final == mine)).sum(axis=1)
    win = bust + (ends * (final < mine)).sum(axis=1)  # below 17, only a dealer bust wins
    return np.stack([lose, draw, win], axis=1)


def _hit(
    player: np.ndarray, shown: np.ndarray, usable: np.ndarray, end: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Next state, probability and reward of each card 1..10 on hitting: each (n, 10)."""
    raised = player[:, None] + np.arange(1, 11)[None, :]
    falls = (usable[:, None] == 1) & (raised > 21)  # the usable ace goes back to 1
    total = np.where(falls, raised - 10, raised)
    bust = total > 21
    stays = _index(np.minimum(total, 21), shown[:, None], np.where(falls, 0, usable[:, None]))
    prob = np.broadcast_to(np.asarray(CARD_PROBS), bust.shape)
    return np.where(bust, end, stays), prob, np.where(bust, -1.0, 0.0)


def _natural() -> np.ndarray:
    """P(draw), P(win) of a player's natural against each showing card: (10, 2).

    The dealer has a natural too only with an ace showing and a ten hidden, or the reverse.
    """
    dealer_natural = np.zeros(10)
    dealer_natural[0] = CARD_PROBS[9]
    dealer_natural[9] = CARD_PROBS[0]
    return np.stack([dealer_natural, 1.0 - dealer_natural], axis=1)


def _deal() -> tuple[np.ndarray, np.ndarray]:
    """The distribution of the first state: over the 200 decision states and the naturals.

    The player's hand after the deal and the automatic hits is independent of the dealer's
    showing card.
    """
    card = np.asarray(CARD_PROBS)
    hand, natural = _player_start()
    hard, ace = np.nonzero(hand > 0)
    total = _hand_value()[hard, ace]
    usable = ((ace == 1) & (hard + 10 <= 21)).astype(int)
    decide = np.zeros(200)
    start = _index(total[:, None], np.arange(1, 11)[None, :], usable[:, None])
    np.add.at(decide, start, hand[hard, ace][:, None] * card[None, :])
    return decide, natural * card


def dealer_final() -> np.ndarray:
    """The exact distribution of the dealer's final sum for each showing card.

    Returns
    -------
    ndarray, shape (10, 6)
        Row ``d - 1`` for showing card d (1 = ace): the probabilities that the dealer ends
        on 17, 18, 19, 20, 21, or busts, after drawing the hidden card and hitting below 17
        (soft 17 included among the sums the dealer sticks on).

    Examples
    --------
    >>> round(float(dealer_final()[5, 5]), 4)  # the dealer busts from a showing 6
    0.4232
    """
    start = np.zeros((10, _HARD, 2))
    start[np.arange(10), np.arange(1, 11), 0] = 1.0
    start[0, 1] = [0.0, 1.0]  # an ace showing
    hand = _play_out(start, DEALER_STICKS)
    value = _hand_value()
    sums = range(DEALER_STICKS, 22)
    final = np.stack([(hand * (value == t)).sum(axis=(1, 2)) for t in sums], axis=1)
    return np.concatenate([final, (hand * (value > 21)).sum(axis=(1, 2))[:, None]], axis=1)


def _hand_value() -> np.ndarray:
    """The sum of a hand with hard total h (aces as 1), with and without an ace: (32, 2)."""
    hard = np.arange(_HARD)
    soft = np.where(hard + 10 <= 21, hard + 10, hard)
    return np.stack([hard, soft], axis=1)


def _play_out(hand: np.ndarray, stop: int) -> np.ndarray:
    """Hit every hand of the distribution ``hand[..., hard, has_ace]`` until its sum >= stop.

    Each round moves the mass of the hands still below ``stop`` by one card; the loop runs
    over draws (at most ``stop`` of them) and cards, never over hands.
    """
    card = CARD_PROBS
    value = _hand_value()
    while True:
        drawing = np.where(value < stop, hand, 0.0)
        if not drawing.any():
            return hand
        hand = hand - drawing
        any_ace = drawing.sum(axis=-1)
        hand[..., 1:, 1] += card[0] * any_ace[..., :-1]
        for c in range(2, 11):
            hand[..., c:, :] += card[c - 1] * drawing[..., :-c, :]


def _player_start() -> tuple[np.ndarray, float]:
    """The player's hand after the deal and the automatic hits, and the natural's chance.

    Returns the distribution over (hard total, has an ace) of the first hand the player
    decides on, naturals excluded (shape (32, 2)), and the probability of a natural.
    """
    card = np.asarray(CARD_PROBS)
    two = np.zeros((_HARD, 2))
    c1, c2 = np.meshgrid(np.arange(1, 11), np.arange(1, 11), indexing="ij")
    np.add.at(two, (c1 + c2, ((c1 == 1) | (c2 == 1)).astype(int)), np.outer(card, card))
    natural = two[11, 1]  # an ace with a ten: hard 11 holding an ace arises no other way
    two[11, 1] = 0.0
    return _play_out(two, PLAYER_MIN), float(natural)
