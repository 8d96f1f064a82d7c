"""Temporal-difference learning (chapters 6, 7 and 12): prediction and control.

One namespace for the TD methods of the course; each lives in a module of its own
(:mod:`rlbook.td.prediction` and :mod:`rlbook.td.batch` for prediction,
:mod:`rlbook.td.control`, :mod:`rlbook.td.multistep` and :mod:`rlbook.td.actor_critic` for
control), re-exported here one name per line.

>>> import rlbook as rl
>>> result = rl.td.q_learning(rl.envs.make("cliff-walking"), episodes=300, runs=4, rng=0)
>>> result.Q.shape
(4, 38, 4)
"""

from rlbook.results import ActorCriticResult, BatchPredictionResult, DoubleQResult
from rlbook.td.actor_critic import (
    actor_critic,
)
from rlbook.td.batch import (
    BATCH_METHODS,
    batch_prediction,
)
from rlbook.td.control import (
    TRACES,
    double_q_learning,
    expected_sarsa,
    q_learning,
    sarsa,
)
from rlbook.td.multistep import (
    n_step_sarsa,
    q_lambda,
)
from rlbook.td.prediction import (
    lambda_return_prediction,
    n_step_prediction,
    prediction,
    true_online_prediction,
)

__all__ = [
    "BATCH_METHODS",
    "TRACES",
    "ActorCriticResult",
    "BatchPredictionResult",
    "DoubleQResult",
    "actor_critic",
    "batch_prediction",
    "double_q_learning",
    "expected_sarsa",
    "lambda_return_prediction",
    "n_step_prediction",
    "n_step_sarsa",
    "prediction",
    "q_lambda",
    "q_learning",
    "sarsa",
    "true_online_prediction",
]
