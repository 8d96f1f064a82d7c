"""Parameter studies: cells, chunks, seeds, stores and executors."""

from __future__ import annotations

import concurrent.futures
import json

import numpy as np
import pytest

import rlbook as rl
from rlbook import experiment


@pytest.fixture(scope="module")
def walk():
    return rl.envs.make("random-walk", n=19, rewards=(-1.0, 1.0))


@pytest.fixture(scope="module")
def pi(walk):
    return rl.policy.uniform(walk)


GRID = {"lam": [0.0, 0.8], "alpha": [0.1, 0.4]}


def study(walk, pi, **options):
    options = {"grid": GRID, "runs": 4, "rng": 7, "chunk": 1, **options}  # 4 chunks
    return experiment.sweep(rl.td.prediction, walk, policy=pi, episodes=3, **options)


def cell_stream(seed, a, b):
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(a, b)))


def test_a_cell_is_the_method_called_on_that_cell_with_its_own_stream(walk, pi):
    result = study(walk, pi)
    assert result.axes == GRID and result.shape == (2, 2) and result.runs == 4
    assert result["history"].shape == (2, 2, 4, 4, 21)
    assert result.cells[2] == {"lam": 0.8, "alpha": 0.1}  # row-major over the axes
    direct = rl.td.prediction(
        walk, pi, episodes=3, runs=4, lam=0.8, alpha=0.1, rng=cell_stream(7, 2, 3)
    )
    np.testing.assert_array_equal(result["history"][1, 0], direct.history)
    np.testing.assert_array_equal(result["returns"][1, 0], direct.returns)
    cell = result.cell(lam=0.8, alpha=0.1)
    assert type(cell) is type(direct) and cell.params == direct.params
    np.testing.assert_array_equal(cell.V, direct.V)
    np.testing.assert_array_equal(cell.terminal, walk.terminal)  # rms_error's default works
    np.testing.assert_array_equal(cell.rms_error(np.zeros(21)), direct.rms_error(np.zeros(21)))


def test_mean_and_sem_are_over_runs(walk, pi):
    result = study(walk, pi)
    returns = result["returns"]
    np.testing.assert_array_equal(result.mean("returns"), returns.mean(axis=2))
    np.testing.assert_allclose(result.sem("returns"), returns.std(axis=2, ddof=1) / 2.0)


def test_same_seed_same_numbers_and_a_list_grid(walk, pi):
    np.testing.assert_array_equal(study(walk, pi)["V"], study(walk, pi)["V"])
    cells = [{"lam": 0.0, "alpha": 0.1}, {"lam": 0.8, "alpha": 0.05}]
    result = study(walk, pi, grid=cells)
    assert result.axes == {"cell": [0, 1]} and result["V"].shape == (2, 4, 21)
    assert result.cell(cell=1).params["alpha"] == 0.05


def test_the_store_resumes_and_computes_only_missing_chunks(walk, pi, tmp_path, monkeypatch):
    store = tmp_path / "study"
    first = study(walk, pi, store=store)
    chunks = sorted(store.glob("chunk-*"))
    assert len(chunks) == 4 and json.loads((store / "sweep.json").read_text())["runs"] == 4
    chunks[1].unlink()
    calls = []
    original = experiment._run_chunk

    def counting(*args):
        calls.append(args[5])
        return original(*args)

    monkeypatch.setattr(experiment, "_run_chunk", counting)
    again = study(walk, pi, store=store)
    assert calls == [(7, 1, 2)]  # only the deleted chunk was played again
    np.testing.assert_array_equal(again["history"], first["history"])


def test_an_interrupted_sweep_keeps_its_finished_chunks(walk, pi, tmp_path, monkeypatch):
    store = tmp_path / "study"
    original = experiment._run_chunk
    played = []

    def interrupted(*args):
        if len(played) == 2:
            raise KeyboardInterrupt
        played.append(args[5])
        return original(*args)

    monkeypatch.setattr(experiment, "_run_chunk", interrupted)
    with pytest.raises(KeyboardInterrupt):
        study(walk, pi, store=store)
    assert len(list(store.glob("chunk-*"))) == 2
    monkeypatch.setattr(experiment, "_run_chunk", original)
    np.testing.assert_array_equal(study(walk, pi, store=store)["V"], study(walk, pi)["V"])


def test_fields_keeps_only_the_named_fields_with_the_same_numbers(walk, pi, tmp_path):
    whole = study(walk, pi)
    kept = study(walk, pi, fields=["returns", "V"], store=tmp_path / "kept")
    assert sorted(kept.fields) == ["V", "returns"]
    np.testing.assert_array_equal(kept["returns"], whole["returns"])
    np.testing.assert_array_equal(kept["V"], whole["V"])
    stored = [chunk.read_bytes() for chunk in (tmp_path / "kept").glob("chunk-*")]
    assert stored and all(b"history" not in chunk for chunk in stored)  # dropped in the worker
    with pytest.raises(KeyError, match="no per-run field 'history'"):
        kept["history"]
    with pytest.raises(ValueError, match=r"cell\(\) rebuilds the whole PredictionResult"):
        kept.cell(lam=0.8, alpha=0.1)
    with pytest.raises(ValueError, match=r"holds a different sweep .*fields"):
        study(walk, pi, fields=["returns"], store=tmp_path / "kept")


@pytest.mark.parametrize(
    ("change", "what"),
    [({"runs": 5}, "runs"), ({"rng": 8}, "entropy"), ({"grid": {"lam": [0.0]}}, "grid")],
)
def test_a_store_of_another_sweep_is_refused(walk, pi, tmp_path, change, what):
    store = tmp_path / "study"
    study(walk, pi, store=store)
    with pytest.raises(ValueError, match=rf"holds a different sweep .*{what}"):
        study(walk, pi, store=store, **change)
    with pytest.raises(ValueError, match=r"holds a different sweep .*fixed"):
        experiment.sweep(
            rl.td.prediction, walk, policy=pi, episodes=4, grid=GRID, runs=4, rng=7, store=store
        )


def test_a_folder_that_is_not_a_store_is_left_alone(walk, pi, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match=r"non-empty directory without a sweep\.json"):
        study(walk, pi, store=tmp_path)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_store_files_respect_the_umask(walk, pi, tmp_path):
    import os

    old = os.umask(0o022)
    try:
        study(walk, pi, store=tmp_path / "study")
    finally:
        os.umask(old)
    for path in (tmp_path / "study").iterdir():
        assert path.stat().st_mode & 0o777 == 0o644, path


def test_a_process_pool_gives_the_serial_numbers(walk, pi):
    serial = study(walk, pi)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        pooled = study(walk, pi, executor=pool)
        packed = study(walk, pi, executor=pool, chunk=2)
    for name in serial.fields:
        np.testing.assert_array_equal(packed[name], study(walk, pi, chunk=2)[name])
    for name in serial.fields:
        np.testing.assert_array_equal(pooled[name], serial[name])


def test_a_dask_cluster_gives_the_serial_numbers(walk, pi):
    distributed = pytest.importorskip("distributed")
    serial = study(walk, pi)
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2) as client:
        on_dask = study(walk, pi, executor=client.get_executor())
    for name in serial.fields:
        np.testing.assert_array_equal(on_dask[name], serial[name])


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"grid": {}}, "grid is empty"),
        ({"grid": {"alpha": []}}, "alpha has no values"),
        ({"grid": []}, "grid is empty"),
        ({"grid": {"alhpa": [0.1]}}, "no parameter 'alhpa' .*did you mean 'alpha'"),
        ({"grid": {"runs": [1, 2]}}, "runs is an argument of sweep"),
        ({"grid": {"episodes": [1, 2]}}, "episodes is both swept and fixed"),
        ({"grid": [{"alpha": 0.1}, {"lam": 0.5}]}, "same parameters"),
        ({"runs": 0}, "runs"),
        ({"fields": ["return"]}, "no field 'return' .*did you mean 'returns'"),
        ({"fields": []}, "fields is empty"),
    ],
)
def test_bad_studies_are_refused_before_any_run(walk, pi, options, message):
    with pytest.raises(ValueError, match=message):
        study(walk, pi, **options)


def test_a_method_by_its_command_line_name(walk, pi):
    by_name = experiment.sweep(
        "td-prediction", walk, policy=pi, episodes=3, grid=GRID, runs=4, rng=7, chunk=1
    )
    np.testing.assert_array_equal(by_name["V"], study(walk, pi)["V"])


def test_cell_needs_a_value_on_the_grid(walk, pi):
    result = study(walk, pi)
    with pytest.raises(ValueError, match="not on the grid"):
        result.cell(lam=0.5, alpha=0.1)
    with pytest.raises(ValueError, match="one value for each axis"):
        result.cell(lam=0.8)
    with pytest.raises(KeyError, match="did you mean 'returns'"):
        result["retuns"]


def test_a_method_that_takes_per_run_values_is_packed_and_means_agree(walk, pi):
    grid = {"lam": [0.0, 0.8], "alpha": [0.1, 0.4]}
    packed = experiment.sweep(rl.td.prediction, walk, policy=pi, episodes=5, grid=grid,
                              runs=50, rng=7)  # fmt: skip
    assert packed.chunks == [(0, 4)]  # one call of 4 x 50 runs
    one_by_one = experiment.sweep(rl.td.prediction, walk, policy=pi, episodes=5, grid=grid,
                                  runs=50, rng=7, chunk=1)  # fmt: skip
    assert one_by_one.chunks == [(0, 1), (1, 2), (2, 3), (3, 4)]
    # The packed call is the method called with the cells' values repeated per run ...
    direct = rl.td.prediction(walk, pi, episodes=5, runs=200, rng=cell_stream(7, 0, 4),
                              lam=np.repeat([0.0, 0.0, 0.8, 0.8], 50),
                              alpha=np.repeat([0.1, 0.4, 0.1, 0.4], 50))  # fmt: skip
    np.testing.assert_array_equal(packed["history"].reshape(200, 6, 21), direct.history)
    # ... and each cell's numbers are a sample of the same experiment as the unpacked cell's.
    error = np.sqrt(np.mean((packed["history"] - V_TRUE)[..., 1:20] ** 2, axis=-1))
    alone = np.sqrt(np.mean((one_by_one["history"] - V_TRUE)[..., 1:20] ** 2, axis=-1))
    a, b = error[..., 1:].mean(axis=-1), alone[..., 1:].mean(axis=-1)  # (2, 2, runs)
    se = np.sqrt(a.var(axis=-1, ddof=1) / 50 + b.var(axis=-1, ddof=1) / 50)
    assert np.all(np.abs(a.mean(axis=-1) - b.mean(axis=-1)) < 4 * se)
    assert packed.cell(lam=0.8, alpha=0.4).params["alpha"] == 0.4


V_TRUE = np.r_[0.0, np.arange(1, 20) / 10 - 1, 0.0]
