"""``rlbook sweep``: a parameter study from the terminal, checked against the Python API."""

from __future__ import annotations

import json

import numpy as np
import pytest

import rlbook as rl
from rlbook.cli import sweep as cli_sweep

WALK = ["--env", "random-walk", "--env-n", "19", "--rewards", "-1,1", "--episodes", "5"]


def study(cli, out, *extra):
    return cli("sweep", "td-prediction", *WALK, "--runs", 6, "--seed", 3, "--out", out,
               "--no-progress", *extra)  # fmt: skip


def test_the_table_is_each_cells_rms_error_against_the_exact_values(cli, tmp_path):
    status, out, err = study(cli, tmp_path / "s", "--alpha", "0.1,0.4", "--lam", "0,0.8",
                             "--json", tmp_path / "s.json")  # fmt: skip
    assert status == 0, err
    walk = rl.envs.make("random-walk", n=19, rewards=(-1, 1))
    pi = rl.policy.uniform(walk)
    v_pi = rl.dp.exact_policy_evaluation(walk, pi).V
    payload = json.loads((tmp_path / "s.json").read_text())
    assert [(c["alpha"], c["lam"]) for c in payload["cells"]] == [
        (0.1, 0.0), (0.1, 0.8), (0.4, 0.0), (0.4, 0.8)
    ]  # fmt: skip
    cells = payload["cells"]
    for a, b in _chunks(tmp_path / "s"):
        # the chunk on its own: its stream, the cells' values repeated per run, and an RMS
        # error over the 19 inner states averaged over episodes 1..5
        rng = np.random.default_rng(np.random.SeedSequence(3, spawn_key=(a, b)))
        values = {k: np.repeat([c[k] for c in cells[a:b]], 6) for k in ("alpha", "lam")}
        packed = {k: v if b - a > 1 else float(v[0]) for k, v in values.items()}
        result = rl.td.prediction(walk, pi, episodes=5, runs=6 * (b - a), rng=rng, **packed)
        per_run = result.rms_error(v_pi)[:, 1:].mean(axis=1).reshape(b - a, 6)
        for cell, errors in zip(cells[a:b], per_run, strict=True):
            assert cell["mean"] == pytest.approx(errors.mean(), rel=1e-12)
            half = 1.959964 * errors.std(ddof=1) / np.sqrt(6)
            assert cell["half_width"] == pytest.approx(half, rel=1e-9)
            row = f"{cell['alpha']:g}  {cell['lam']:g}  {cell['mean']:.4g}"
            assert " ".join(row.split()) in " ".join(out.split())
    assert payload["axes"] == {"alpha": [0.1, 0.4], "lam": [0.0, 0.8]}
    assert payload["env_options"]["n"] == 19 and payload["seed"] == 3


def _chunks(store):
    manifest = json.loads((store / "sweep.json").read_text())
    return [tuple(c) for c in manifest["chunks"]]


def test_the_same_command_resumes_from_its_store(cli, tmp_path):
    status, first, err = study(cli, tmp_path / "s", "--alpha", "0.1,0.2,0.4")
    assert status == 0, err
    chunks = sorted((tmp_path / "s").glob("chunk-*"))
    stamps = [p.stat().st_mtime_ns for p in chunks]
    chunks[-1].unlink()
    status, again, err = study(cli, tmp_path / "s", "--alpha", "0.1,0.2,0.4")
    assert status == 0, err
    assert again == first
    assert [p.stat().st_mtime_ns for p in chunks[:-1]] == stamps[:-1]  # not rewritten
    status, _, err = study(cli, tmp_path / "s", "--alpha", "0.1,0.2")
    assert status == 2 and "holds a different sweep" in cli.one_error_line(err)


def test_without_a_seed_the_study_draws_one_and_resumes_with_it(cli, tmp_path):
    argv = ["sweep", "td-prediction", *WALK, "--runs", 4, "--alpha", "0.1,0.2", "--out",
            tmp_path / "s", "--no-progress"]  # fmt: skip
    status, first, err = cli(*argv)
    assert status == 0, err
    status, again, err = cli(*argv)
    assert status == 0, err
    assert again == first and "seed " in first


def test_a_process_pool_prints_the_serial_table(cli, tmp_path):
    status, serial, _ = study(cli, tmp_path / "a", "--alpha", "0.1,0.4")
    status, pooled, err = study(cli, tmp_path / "b", "--alpha", "0.1,0.4", "--workers", "2")
    assert status == 0, err
    assert pooled.replace(str(tmp_path / "b"), "") == serial.replace(str(tmp_path / "a"), "")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--alpah", "0.1,0.2"], "unrecognized arguments: --alpah"),
        (["--alpha", ","], "--alpha has an empty list of values"),
        (["--alpha", "0.1,x"], "'x' in '0.1,x' is not a valid float"),
        (["--alpha", "0.1,0.1"], "lists a value twice"),
        (["--alpha", "0.1,-2"], "--alpha -2.0: alpha"),
        (["--alpha", "0.1"], "nothing to sweep"),
        (["--alpha", "0.1,0.2", "--plot", "x.jpgg"], "jpgg"),
        (["--alpha", "0.1,0.2", "--workers", "0"], "--workers must be at least 1"),
    ],
)
def test_bad_studies_are_one_line_before_any_run(cli, tmp_path, extra, message):
    status, _, err = study(cli, tmp_path / "s", *extra)
    assert status == 2 and message in cli.one_error_line(err)
    assert not list((tmp_path / "s").glob("chunk-*"))  # nothing was run


def test_a_dp_method_is_not_swept(cli, tmp_path):
    status, _, err = cli("sweep", "value-iteration", "--gamma", "0.9,0.99", "--out", tmp_path)
    assert status == 2 and "dynamic programming" in cli.one_error_line(err)


def test_the_plot_draws_a_curve_per_setting_over_alpha():
    rows = [{"alpha": a, "lam": lam, "mean": a + lam, "half_width": 0.01, "diverged": 0}
            for lam in (0.0, 0.8) for a in (0.1, 0.2, 0.4)]  # fmt: skip
    figure = cli_sweep.draw(rows, ["lam", "alpha"], "RMS error", "study")
    ax = figure.axes[0]
    assert ax.get_xlabel() == "α"
    assert [line.get_label() for line in ax.get_lines()] == ["λ = 0", "λ = 0.8"]
    np.testing.assert_allclose(ax.get_lines()[1].get_ydata(), [0.9, 1.0, 1.2])


def test_a_diverging_setting_runs_off_the_top_of_the_plot_with_a_note():
    # lambda = 0.9 diverges at alpha = 0.8 (as TD(lambda) on the walk does): the book's way is
    # to let it leave the axes, keep every minimum in view, and leave the others' scale alone
    rows = [
        {
            "alpha": a,
            "lam": lam,
            "mean": 0.3 + 0.2 * a + lam / 10,
            "half_width": 0.01,
            "diverged": 0,
        }
        for lam in (0.0, 0.4, 0.9)
        for a in (0.1, 0.2, 0.4, 0.6, 0.8)
    ]
    rows[-1].update(mean=1.8e7, half_width=2.7e7)  # fmt: skip
    figure = cli_sweep.draw(rows, ["lam", "alpha"], "RMS error", "study")
    ax = figure.axes[0]
    low, high = ax.get_ylim()
    finite = [row["mean"] for row in rows[:-1]]
    assert low < min(finite) and max(finite) < high < 2  # all the others on a readable scale
    notes = [text.get_text() for text in ax.texts if text.get_text().startswith("y clipped")]
    assert len(notes) == 1 and "1.8e+07" in notes[0]
    for band in ax.collections:  # no interval band is drawn where the mean is off the axes
        for path in band.get_paths():
            assert path.vertices[:, 1].max() < high


def test_a_bandit_sweep_reports_the_average_reward(cli, tmp_path):
    status, out, err = cli("sweep", "ucb", "--c", "0.5,2", "--steps", "50", "--runs", "20",
                           "--seed", "1", "--out", tmp_path / "s", "--no-progress")  # fmt: skip
    assert status == 0, err
    assert "average reward over the steps" in out
    python = rl.experiment.sweep(rl.bandits.ucb, rl.bandits.make("testbed"), grid={"c": [0.5, 2.0]},
                                 steps=50, runs=20, rng=1)  # fmt: skip
    means = python.mean("rewards").mean(axis=-1)
    printed = [float(line.split()[1]) for line in out.splitlines()[2:4]]
    np.testing.assert_allclose(printed, means, rtol=5e-4)


@pytest.mark.parametrize(
    ("argv", "kept"),
    [
        (["td-prediction", *WALK, "--alpha", "0.1,0.4"], "history"),
        (["q-learning", "--env", "cliff-walking", "--episodes", "5", "--alpha", "0.1,0.5"],
         "returns"),
        (["ucb", "--c", "0.5,2", "--steps", "50"], "rewards"),
    ],
)  # fmt: skip
def test_the_store_keeps_only_what_the_table_is_made_of(cli, tmp_path, argv, kept):
    import pickle

    status, _, err = cli("sweep", *argv, "--runs", 4, "--seed", 2, "--out", tmp_path / "s",
                         "--no-progress")  # fmt: skip
    assert status == 0, err
    chunks = sorted((tmp_path / "s").glob("chunk-*"))
    assert chunks
    for chunk in chunks:
        assert list(pickle.loads(chunk.read_bytes())["per_run"]) == [kept]
