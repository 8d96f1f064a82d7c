"""The catalogue of algorithms that ``rlbook run`` and ``rlbook solve`` know by name.

Each entry names the function that implements it; the command line reads the function's
keyword-only parameters to make its options, and the first line of its docstring to describe
it. Adding an algorithm to the command line is adding one :class:`Algorithm` line here.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable, Mapping
from typing import Any

from rlbook._registry import Registry, first_line


@dataclasses.dataclass(frozen=True)
class Algorithm:
    """One named algorithm.

    Attributes
    ----------
    name : str
        The command-line name (``value-iteration``).
    module, function : str
        Where it lives: ``rlbook.<module>.<function>``.
    kind : str
        ``"dp"`` (a planning method given the whole MDP), ``"bandit"`` (an action-selection
        method on a bandit problem) or ``"learning"`` (learns from simulated experience of
        an MDP); the command line reports each kind in its own way.
    policy : str or None
        For methods that evaluate a given policy, which one the command line passes
        (``"uniform"``: the equiprobable random policy; ``"optimal-from-uniform"``: an
        optimal policy of the MDP as the target, learned from the random behaviour policy).
    defaults : mapping
        Command-line defaults for parameters the function leaves without one (``steps``,
        ``epsilon``, ...), and ``env``, the problem used when ``--env`` is not given.
    """

    name: str
    module: str
    function: str
    kind: str
    policy: str | None = None
    defaults: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def load(self) -> Callable[..., Any]:
        """The implementing function.

        Returns
        -------
        callable
            ``rlbook.<module>.<function>``, imported on first use.
        """
        return getattr(importlib.import_module(f"rlbook.{self.module}"), self.function)

    @property
    def problems(self) -> Registry[Any]:
        """The registry whose ``make(name, **options)`` builds this kind's problems."""
        module, registry = PROBLEMS[self.kind]
        return getattr(importlib.import_module(module), registry)

    @property
    def summary(self) -> str:
        """The first line of the function's docstring."""
        return first_line(self.load(), self.name)


#: Where each kind of algorithm finds its problems (``--env NAME``): module, registry.
PROBLEMS = {
    "dp": ("rlbook.envs", "ENVIRONMENTS"),
    "learning": ("rlbook.envs", "ENVIRONMENTS"),
    "bandit": ("rlbook.bandits", "PROBLEMS"),
}

#: The book's sizes for a bandit experiment (Figure 2.2).
_BANDIT_SIZE = {"steps": 1000, "runs": 2000, "env": "testbed"}
_BINARY_SIZE = {"steps": 500, "runs": 2000, "env": "binary-a"}
#: Learning from episodes: enough runs for a confidence interval, a few seconds at most.
_LEARNING_SIZE = {"runs": 10}
_PREDICTION = {"runs": 10, "episodes": 100, "env": "random-walk", "alpha": 0.1}

# Laid out as a table (so ``fmt: skip``): an algorithm a line, read down the columns.
_ALGORITHMS = (
    Algorithm("policy-evaluation", "dp", "policy_evaluation", "dp", policy="uniform"),
    Algorithm("exact-policy-evaluation", "dp", "exact_policy_evaluation", "dp", policy="uniform"),
    Algorithm("policy-iteration", "dp", "policy_iteration", "dp"),
    Algorithm("value-iteration", "dp", "value_iteration", "dp"),
    Algorithm("async-value-iteration", "dp", "async_value_iteration", "dp"),
    Algorithm("epsilon-greedy", "bandits", "epsilon_greedy", "bandit",
              defaults={**_BANDIT_SIZE, "epsilon": 0.1}),
    Algorithm("softmax", "bandits", "softmax", "bandit", defaults={**_BANDIT_SIZE, "tau": 0.1}),
    Algorithm("ucb", "bandits", "ucb", "bandit", defaults={**_BANDIT_SIZE, "c": 2.0}),
    Algorithm("gradient-bandit", "bandits", "gradient_bandit", "bandit",
              defaults={**_BANDIT_SIZE, "alpha": 0.1}),
    Algorithm("learning-automaton", "bandits", "learning_automaton", "bandit",
              defaults={**_BINARY_SIZE, "alpha": 0.1}),
    Algorithm("supervised", "bandits", "supervised", "bandit", defaults=_BINARY_SIZE),
    Algorithm("sarsa", "td", "sarsa", "learning", defaults=_LEARNING_SIZE),
    Algorithm("q-learning", "td", "q_learning", "learning", defaults=_LEARNING_SIZE),
    Algorithm("expected-sarsa", "td", "expected_sarsa", "learning", defaults=_LEARNING_SIZE),
    Algorithm("double-q-learning", "td", "double_q_learning", "learning",
              defaults=_LEARNING_SIZE),
    Algorithm("n-step-sarsa", "td", "n_step_sarsa", "learning", defaults=_LEARNING_SIZE),
    Algorithm("q-lambda", "td", "q_lambda", "learning", defaults=_LEARNING_SIZE),
    Algorithm("actor-critic", "td", "actor_critic", "learning", defaults=_LEARNING_SIZE),
    Algorithm("td-prediction", "td", "prediction", "learning", policy="uniform",
              defaults=_PREDICTION),
    Algorithm("n-step-td", "td", "n_step_prediction", "learning", policy="uniform",
              defaults={**_PREDICTION, "n": 4}),
    Algorithm("lambda-return", "td", "lambda_return_prediction", "learning", policy="uniform",
              defaults={**_PREDICTION, "lam": 0.8}),
    Algorithm("true-online-td", "td", "true_online_prediction", "learning", policy="uniform",
              defaults={**_PREDICTION, "lam": 0.8}),
    Algorithm("batch-td", "td", "batch_prediction", "learning", policy="uniform",
              defaults={**_PREDICTION, "alpha": 0.001, "episodes": 50}),
    Algorithm("mc-prediction", "mc", "prediction", "learning", policy="uniform",
              defaults={**_PREDICTION, "episodes": 1000, "alpha": None}),
    Algorithm("mc-off-policy-prediction", "mc", "off_policy_prediction", "learning",
              policy="optimal-from-uniform", defaults={**_PREDICTION, "episodes": 1000}),
    Algorithm("mc-exploring-starts", "mc", "exploring_starts", "learning",
              defaults={"runs": 10, "episodes": 10_000, "env": "blackjack"}),
    Algorithm("mc-control", "mc", "on_policy_control", "learning",
              defaults={"runs": 10, "episodes": 1000, "epsilon": 0.1}),
    Algorithm("mc-off-policy-control", "mc", "off_policy_control", "learning",
              defaults={"runs": 10, "episodes": 1000}),
)  # fmt: skip


#: Every algorithm by its command-line name, in the order of the course.
ALGORITHMS: Registry[Algorithm] = Registry(
    "algorithm", ((a.name, a) for a in _ALGORITHMS), builder=Algorithm.load
)


def _of_kind(kind: str | None) -> Registry[Algorithm]:
    return ALGORITHMS if kind is None else ALGORITHMS.select(lambda a: a.kind == kind)


def names(kind: str | None = None) -> list[str]:
    """Names of the algorithms (of one ``kind`` if given).

    Parameters
    ----------
    kind : str, optional
        Only the algorithms of this kind (``"dp"``, ``"bandit"`` or ``"learning"``); all by
        default.

    Returns
    -------
    list of str
        Command-line names, in the order of ``ALGORITHMS``.
    """
    return _of_kind(kind).names()


def get(name: str, kind: str | None = None) -> Algorithm:
    """The algorithm called ``name``; ValueError with a "did you mean" otherwise.

    Parameters
    ----------
    name : str
        A command-line name, one of :func:`names`.
    kind : str, optional
        Accept only an algorithm of this kind (``"dp"``, ``"bandit"`` or ``"learning"``);
        any by default.

    Returns
    -------
    Algorithm
        The catalogue entry.
    """
    return _of_kind(kind).get(name)
