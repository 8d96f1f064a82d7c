"""Small array helpers shared by every layer (one copy each)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph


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


def reachable(n: int, source: np.ndarray, target: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Which of the nodes 0 .. n - 1 are reachable from ``starts`` along edges source -> target.

    One breadth-first search from a virtual node joined to every start: O(n + edges).

    Parameters
    ----------
    n : int
        The number of nodes (states).
    source, target : ndarray of int
        The edges ``source[i] -> target[i]``.
    starts : ndarray of int
        Where the search begins (each is reachable).

    Returns
    -------
    ndarray of bool, shape (n,)
        ``True`` for every node reachable from a start.
    """
    rows = np.concatenate([np.full(len(starts), n), np.asarray(source)])
    cols = np.concatenate([np.asarray(starts), np.asarray(target)])
    graph = sp.csr_array((np.ones(rows.size), (rows, cols)), shape=(n + 1, n + 1))
    seen = np.zeros(n + 1, bool)
    seen[csgraph.breadth_first_order(graph, n, directed=True, return_predecessors=False)] = True
    return seen[:n]
