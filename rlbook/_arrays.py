"""Small array helpers shared by every layer (one copy each)."""

from __future__ import annotations

import numpy as np


def readonly(array: np.ndarray) -> np.ndarray:
    """A read-only view of ``array`` (the caller's array keeps its own flags; nothing is copied).

    Parameters
    ----------
    array : ndarray
        Any array.

    Returns
    -------
    ndarray
        ``array`` itself when it is already read-only, else a read-only view of it.
    """
    if not array.flags.writeable:
        return array
    view = array.view()
    view.setflags(write=False)
    return view
