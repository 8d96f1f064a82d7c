"""The course environments, each a :class:`rlbook.FiniteMDP` built to the textbook's spec.

``make(name, **options)`` builds one by name; ``names()`` lists them. Every environment is also
registered with gymnasium as ``rlbook/<Name>-v0`` (``gymnasium.make("rlbook/Gridworld-v0")``
once rlbook is imported), simulated by :meth:`rlbook.FiniteMDP.to_gymnasium`.

Examples
--------
>>> import rlbook as rl
>>> rl.envs.make("gridworld")
FiniteMDP('gridworld': 16 states (2 terminal), 4 actions, 64 outcomes, gamma=1)
>>> rl.envs.make("gridwrld")
Traceback (most recent call last):
...
ValueError: unknown environment 'gridwrld' (did you mean 'gridworld'?); choose from ...
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from typing import Any

import gymnasium as gym

from rlbook._validation import did_you_mean, unknown_name
from rlbook.mdp import FiniteMDP

#: name -> (module, builder function, gymnasium id)
ENVIRONMENTS = {
    "gridworld": ("grid", "gridworld", "rlbook/Gridworld-v0"),
    "gridworld-5x5": ("grid", "gridworld_5x5", "rlbook/Gridworld5x5-v0"),
    "windy-gridworld": ("grid", "windy_gridworld", "rlbook/WindyGridworld-v0"),
    "cliff-walking": ("grid", "cliff_walking", "rlbook/CliffWalking-v0"),
    "random-walk": ("walks", "random_walk", "rlbook/RandomWalk-v0"),
    "short-corridor": ("walks", "short_corridor", "rlbook/ShortCorridor-v0"),
    "gambler": ("gambler", "gambler", "rlbook/Gambler-v0"),
    "car-rental": ("car_rental", "car_rental", "rlbook/CarRental-v0"),
    "blackjack": ("blackjack", "blackjack", "rlbook/Blackjack-v0"),
    "maximization-bias": ("bias", "maximization_bias", "rlbook/MaximizationBias-v0"),
}

__all__ = ["ENVIRONMENTS", "builder", "describe", "from_ascii", "make", "names"]


def names() -> list[str]:
    """The names :func:`make` accepts, in the order of the course.

    Returns
    -------
    list of str
        The keys of ``ENVIRONMENTS``.
    """
    return list(ENVIRONMENTS)


def builder(name: str) -> Callable[..., FiniteMDP]:
    """The function that builds environment ``name`` (its keywords are the options).

    Parameters
    ----------
    name : str
        An environment name, one of :func:`names`; anything else is a ValueError.

    Returns
    -------
    callable
        The builder, e.g. :func:`rlbook.envs.grid.gridworld`, returning a FiniteMDP.
    """
    if name not in ENVIRONMENTS:
        raise unknown_name("environment", name, ENVIRONMENTS)
    module, function, _ = ENVIRONMENTS[name]
    return getattr(importlib.import_module(f"{__name__}.{module}"), function)


def describe(name: str) -> str:
    """The first line of the builder's docstring: what the environment is.

    Parameters
    ----------
    name : str
        An environment name, one of :func:`names`; anything else is a ValueError.

    Returns
    -------
    str
        One line citing the book's example (``name`` itself if the builder has no docstring).
    """
    doc = inspect.getdoc(builder(name)) or ""
    return doc.splitlines()[0] if doc else name


def make(name: str, **options: Any) -> FiniteMDP:
    """Build the environment called ``name`` with its keyword ``options``.

    Parameters
    ----------
    name : str
        An environment name, one of :func:`names`.
    **options
        Keyword arguments of the environment's :func:`builder` (e.g. ``ph=0.25``).

    Returns
    -------
    FiniteMDP
        The environment, freshly built.

    Raises
    ------
    ValueError
        With a "did you mean" for an unknown name or option.
    """
    build = builder(name)
    params = inspect.signature(build).parameters
    for key in options:
        if key not in params:
            raise ValueError(
                f"{name} has no option {key!r}{did_you_mean(key, params)}; "
                f"its options are {', '.join(params) or 'none'}"
            )
    return build(**options)


def make_gymnasium(name: str, render_mode: str | None = None, **options: Any) -> gym.Env:
    """Entry point of the gymnasium registrations: ``make(name, **options).to_gymnasium()``.

    Parameters
    ----------
    name : str
        An environment name, one of :func:`names`.
    render_mode : {None, "ansi"}
        Gymnasium's render mode; ``"ansi"`` renders the current state's label as text.
    **options
        Keyword arguments of the environment's :func:`builder`.

    Returns
    -------
    gymnasium.Env
        A simulator of the MDP (see :meth:`rlbook.FiniteMDP.to_gymnasium`).
    """
    return make(name, **options).to_gymnasium(render_mode=render_mode)


def __getattr__(name: str) -> Any:
    # The ASCII-map builder lives in .grid; import it on first use.
    if name == "from_ascii":
        from rlbook.envs.grid import from_ascii

        return from_ascii
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _register() -> None:
    for name, (_, _, env_id) in ENVIRONMENTS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=make_gymnasium, kwargs={"name": name})


_register()
