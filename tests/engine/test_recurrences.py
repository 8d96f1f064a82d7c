"""The vectorised recurrences of rlbook.engine.prediction, against their plain forms."""

import numpy as np

from rlbook.engine.prediction import backward_sum, backward_sum_segments


def test_segmented_backward_sums_are_the_padded_ones_exactly():
    rng = np.random.default_rng(0)
    T = rng.integers(1, 40, size=25)  # episodes of 1 .. 39 steps, one after another
    c = rng.normal(size=T.sum())
    beta_row = rng.uniform(0.5, 1.0, size=T.size)  # one factor per episode
    t = np.arange(T.sum()) - np.repeat(np.cumsum(T) - T, T)
    left = np.repeat(T, T) - 1 - t
    padded = np.zeros((T.size, T.max()))
    padded[np.repeat(np.arange(T.size), T), t] = c
    for beta, column in ((0.9, 0.9), (np.repeat(beta_row, T), beta_row[:, None])):
        rows = backward_sum(padded, column)
        flat = backward_sum_segments(c, beta, left)
        np.testing.assert_array_equal(flat, rows[np.repeat(np.arange(T.size), T), t])
