"""The figures' randomness: child generators per curve, and seeds that replay a stream.

Every figure takes one ``rng`` and derives the rest from it here, so that its numbers depend
on that seed only (SPEC 7): :func:`children` gives independent generators (one per curve),
:func:`restart_seed` the seed that replays a generator's stream from its start (common
random numbers: every point of a sweep sees the same episodes).
"""

from __future__ import annotations

from typing import cast

import numpy as np

from rlbook._validation import RNGLike


def children(rng: RNGLike, n: int) -> list[np.random.Generator]:
    """``n`` independent child generators of ``rng``, one per curve of a figure."""
    return np.random.default_rng(rng).spawn(n)


def restart_seed(generator: np.random.Generator) -> np.random.SeedSequence:
    """The SeedSequence ``generator`` was made from: as ``rng``, it replays its stream."""
    # numpy types it as the ISeedSequence interface; default_rng and spawn make SeedSequences
    return cast(np.random.SeedSequence, generator.bit_generator.seed_seq)


def shared_seed(rng: RNGLike) -> np.random.SeedSequence:
    """One child seed of ``rng``: the seed of a figure's sweeps, or of curves that restart."""
    return restart_seed(children(rng, 1)[0])
