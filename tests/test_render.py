"""Values and policies as text."""

import numpy as np

import rlbook as rl
from rlbook.render import format_policy, format_values


def test_grid_values_and_arrows():
    mdp = rl.envs.make("gridworld")
    V = rl.dp.exact_policy_evaluation(mdp, rl.policy.uniform(mdp)).V
    rows = format_values(mdp, V, digits=0).splitlines()
    assert rows[0].split() == ["0", "-14", "-20", "-22"]
    best = rl.dp.value_iteration(mdp).policy
    picture = format_policy(mdp, best).splitlines()
    assert picture[0].split()[0] == "■" and picture[3].split()[-1] == "■"
    assert picture[0].split()[1] == "←" and picture[1].split()[0] == "↑"
    assert picture[1].split()[1] in ("↑←", "←↑")  # two shortest ways to the corner


def test_non_grid_mdp_prints_one_line_per_state_and_elides_long_tables():
    mdp = rl.envs.make("gambler")
    text = format_values(mdp, np.linspace(0, 1, mdp.n_states), digits=2)
    lines = text.splitlines()
    assert lines[0].split() == ["0", "0.00"]
    assert "more)" in text and len(lines) < mdp.n_states
