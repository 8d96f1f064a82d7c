"""The figure registry and the DP figures, tested on the numbers they plot (quick size)."""

import json

import numpy as np
import pytest

import rlbook as rl
from rlbook import figures

FIGURE_4_1 = {
    1: [[0.0, -1.0, -1.0, -1.0], [-1.0, -1.0, -1.0, -1.0]],
    2: [[0.0, -1.7, -2.0, -2.0], [-1.7, -2.0, -2.0, -2.0]],
    3: [[0.0, -2.4, -2.9, -3.0], [-2.4, -2.9, -3.0, -2.9]],
    10: [[0.0, -6.1, -8.4, -9.0], [-6.1, -7.7, -8.4, -8.4]],
}


def test_registry_declarations():
    names = figures.names()
    assert len(names) == len(set(names))
    for name in names:
        spec = figures.spec(name)
        assert spec.name == name and spec.title and spec.section
        assert isinstance(spec.seed, int)
    with pytest.raises(ValueError, match="did you mean 'dp-gambler'"):
        figures.spec("dp-gamble")


def test_gridworld_5x5_figure_shows_figures_3_2_and_3_5():
    data = figures.make("dp-gridworld-5x5", quick=True).data
    assert data["v_pi"][0].round(1).tolist() == [3.3, 8.8, 4.4, 5.3, 1.5]
    assert data["v_star"][0].round(1).tolist() == [22.0, 24.4, 22.0, 19.4, 17.5]
    assert data["v_star"][4, 4].round(1) == 11.7


def test_policy_evaluation_figure_shows_figure_4_1():
    result = figures.make("dp-gridworld-policy-evaluation", quick=True)
    values = result.data["values"]
    assert np.all(values[0] == 0)
    for i, k in enumerate(figures.ch04_dp.FIGURE_4_1_SWEEPS[1:5], start=1):
        np.testing.assert_allclose(values[i, :2], FIGURE_4_1[k], atol=0.051)  # book: 1 decimal
    assert values[5, 0].round(0).tolist() == [0, -14, -20, -22]
    # The book's observation: from k = 3 on, the greedy policy is already optimal
    # (it takes only optimal actions); at k = 1 it is not.
    mdp = rl.envs.make("gridworld")
    optimal = rl.dp.value_iteration(mdp).policy > 0
    greedy = result.data["policies"] > 0
    for k in (3, 4, 5):
        assert not np.any(greedy[k] & ~optimal), k
    assert np.any(greedy[1] & ~optimal)


def test_car_rental_figure_shows_figure_4_2():
    data = figures.make("dp-car-rental", quick=True).data
    policies, V = data["policies"], data["V"]
    assert len(policies) == 5  # pi_0 .. pi_4
    assert np.all(policies[0] == 0)
    # pi_4 moves the most cars from a full first location to an empty second one
    assert policies[-1][20, 0] == 5
    assert policies[-1][0, 20] < 0
    # The book's value axis runs from 420 to 612 (its top tick); an independent dense solve
    # of the same rules gives 421.4 at (0, 0) and 637.0 at (20, 20).
    assert np.nanmin(V) == pytest.approx(421.4, abs=0.5) and V[0, 0] == np.nanmin(V)
    assert np.nanmax(V) == pytest.approx(637.0, abs=0.5) and V[20, 20] == np.nanmax(V)


def test_gambler_figure_shows_figure_4_3():
    data = figures.make("dp-gambler", quick=True).data
    V, capital = data["V"], data["capital"]
    for s, v in ((25, 0.16), (50, 0.4), (75, 0.64)):
        assert V[capital == s][0] == pytest.approx(v, abs=1e-6)
    sweeps = data["sweeps"]
    assert np.all(np.diff(sweeps, axis=0) >= -1e-12)  # value iteration from 0 only rises
    assert np.all(sweeps[-1] <= V + 1e-9)
    assert data["stake"][capital == 50][0] == 50  # bold play at 50
    assert data["stake"][capital == 1][0] == 1


def test_save_is_atomic_and_keeps_other_gallery_entries(tmp_path):
    figures.update_gallery(
        tmp_path,
        {
            "name": "dp-gambler",
            "title": "t",
            "section": "s",
            "seed": 0,
            "seconds": 1.0,
            "size": "full",
            "command": "rlbook figures dp-gambler",
        },
    )
    record = figures.save("dp-gridworld-5x5", tmp_path, quick=True)
    assert record["seconds"] >= 0 and record["size"] == "quick"
    gallery = json.loads((tmp_path / "gallery.json").read_text())
    assert list(gallery) == ["dp-gridworld-5x5", "dp-gambler"]  # course order, both kept
    text = (tmp_path / "README.md").read_text()
    assert "dp-gambler.png" in text and "dp-gridworld-5x5.png" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "README.md",
        "dp-gridworld-5x5.png",
        "gallery.json",
    ]
