"""rlbook: the working code of a reinforcement-learning course.

One finite-MDP data model (:class:`FiniteMDP`) shared by every tabular method, the course's
environments (:mod:`rlbook.envs`), multi-armed bandits (:mod:`rlbook.bandits`), dynamic
programming (:mod:`rlbook.dp`), Monte Carlo (:mod:`rlbook.mc`) and TD methods
(:mod:`rlbook.td`), their results (:mod:`rlbook.results`), the plain single-run version of
every boxed algorithm to read (:mod:`rlbook.reference`), plots (:mod:`rlbook.plot`) and the
textbook's figures (:mod:`rlbook.figures`).

The submodules that need matplotlib (``plot``, ``figures``) are imported on first use, so
``import rlbook`` stays quick.

>>> import rlbook as rl
>>> mdp = rl.envs.make("gridworld-5x5")
>>> result = rl.dp.value_iteration(mdp, tol=1e-10)
>>> round(float(result.V[mdp.state_index((0, 1))]), 1)
24.4
"""

from __future__ import annotations

import importlib
from typing import Any

from rlbook import envs, policy
from rlbook.mdp import FiniteMDP

__version__ = "0.1.0"

__all__ = [
    "FiniteMDP",
    "bandits",
    "dp",
    "envs",
    "figures",
    "mc",
    "plot",
    "policy",
    "reference",
    "results",
    "td",
]

_LAZY = ("bandits", "dp", "figures", "mc", "plot", "reference", "results", "td")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
