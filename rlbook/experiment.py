"""Parameter studies: one method over a grid of settings, every cell with many runs.

Most of the book's figures are parameter studies (alpha x lambda x 100 runs in Figures 12.3,
12.6 and 12.8; n x alpha in Figure 7.2; methods x alpha in Figures 2.6 and 6.3).
:func:`sweep` runs one::

    study = rl.experiment.sweep(rl.td.prediction, walk, policy=pi, episodes=10, runs=100,
                                grid={"lam": [0, 0.4, 0.8], "alpha": [0.1, 0.2, 0.4]})
    study["history"].shape     # (3, 3, 100, 11, 21): (*grid, runs, ...)
    study.cell(lam=0.8, alpha=0.2).rms_error(v_true)

A grid is a grid of independent cells. When the method takes the swept parameters one value
per run (its ``per_run`` attribute names them), several cells are packed along the runs axis
and played in one lockstep call, so numpy's per-tick overhead is paid once per chunk instead of
once per cell; otherwise each cell is its own call. Chunks go to any
``concurrent.futures.Executor`` (serial by default, a process pool, or a Dask cluster's
``Client.get_executor()``), and with ``store=DIR`` each finished chunk is written to disk at
once, so an interrupted sweep resumes where it stopped.

Randomness: chunk ``[a, b)`` (cells a..b-1 in grid order) is seeded by the SeedSequence with the
sweep's entropy and spawn key ``(a, b)``; an unpacked cell ``c`` by spawn key ``(c, c + 1)``. The
numbers therefore depend on the seed, the grid and the chunking (recorded in the result and
the store), never on the executor, the order chunks finish in, or a resumption.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import hashlib
import importlib
import inspect
import itertools
import json
import os
import pickle
import typing
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rlbook._api import namespace
from rlbook._files import write_bytes
from rlbook._validation import RNGLike, did_you_mean, seed_of
from rlbook.results import Result

__all__ = ["SweepResult", "sweep"]

#: Result fields that describe the problem, not a run: kept once, never stacked.
STATIC_FIELDS = frozenset({"allowed", "terminal"})

#: The default bound on runs per packed call (cells x runs), which bounds memory.
RUNS_PER_CALL = 2000


@dataclasses.dataclass(frozen=True)
class _Plan:
    """What one sweep is: its cells in grid order, their chunks, and its identity."""

    method: Callable[..., Any]
    env: Any
    axes: dict[str, list[Any]]
    shape: tuple[int, ...]
    cells: list[dict[str, Any]]
    chunks: list[tuple[int, int]]
    packed: bool
    runs: int
    entropy: int
    fixed: dict[str, Any]
    keep: tuple[str, ...] | None = None

    def identity(self) -> dict[str, Any]:
        """What a store must match to be reused (JSON-able)."""
        from rlbook import __version__

        return {
            "method": _qualified_name(self.method),
            "env": _fingerprint(self.env),
            "grid": [_fingerprint(cell) for cell in self.cells],
            "axes": {name: [repr(v) for v in values] for name, values in self.axes.items()},
            "runs": self.runs,
            "entropy": str(self.entropy),
            "chunks": [list(chunk) for chunk in self.chunks],
            "fixed": {name: _fingerprint(value) for name, value in sorted(self.fixed.items())},
            "fields": None if self.keep is None else list(self.keep),
            "version": __version__,
        }


@dataclasses.dataclass(frozen=True, eq=False)
class SweepResult:
    """The numbers of a parameter study, every field with the grid's axes in front.

    Attributes
    ----------
    method : str
        The method swept (its function's name).
    axes : dict of str to list
        The swept parameters and their values, in grid order; a list-of-dicts grid has the
        single axis ``"cell"`` (the cells' indices) and keeps its cells in :attr:`cells`.
    cells : list of dict
        Every cell's settings, in grid order (row-major over ``axes``).
    runs : int
        Runs per cell.
    fields : dict of str to ndarray
        Each per-run field of the method's result, shape (*grid shape, runs, ...).
    static : dict
        The method's result fields that are the same in every cell (``allowed``, ...).
    result_type : type
        The method's result class, which :meth:`cell` rebuilds.
    entropy : int
        The root of the sweep's randomness (its seed, or fresh entropy when none was given).
    chunks : list of (int, int)
        The cells played together, as half-open ranges of cell indices.
    seed : int or None
        The int seed the sweep was given.
    """

    method: str
    axes: dict[str, list[Any]]
    cells: list[dict[str, Any]]
    runs: int
    fields: dict[str, np.ndarray]
    static: dict[str, Any]
    result_type: type
    entropy: int
    chunks: list[tuple[int, int]]
    seed: int | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid's shape (one entry per axis)."""
        return tuple(len(values) for values in self.axes.values())

    def __getitem__(self, name: str) -> np.ndarray:
        """Field ``name`` of every cell and run: shape (*grid shape, runs, ...)."""
        if name not in self.fields:
            raise KeyError(
                f"{self.method} results have no per-run field {name!r}"
                f"{did_you_mean(name, self.fields)}; they have {', '.join(self.fields)}"
            )
        return self.fields[name]

    def mean(self, name: str) -> np.ndarray:
        """The mean over runs of field ``name``: shape (*grid shape, ...).

        Parameters
        ----------
        name : str
            A per-run field (``"returns"``, ``"history"``, ...).

        Returns
        -------
        ndarray
            The mean; a cell where some run diverged (inf or nan) shows it.
        """
        return self[name].mean(axis=len(self.axes))

    def sem(self, name: str) -> np.ndarray:
        """The standard error of :meth:`mean` (sample standard deviation / sqrt(runs)).

        Parameters
        ----------
        name : str
            A per-run field.

        Returns
        -------
        ndarray
            Shape (*grid shape, ...); zero with a single run.
        """
        if self.runs < 2:
            return np.zeros_like(self.mean(name))
        return self[name].std(axis=len(self.axes), ddof=1) / np.sqrt(self.runs)

    def cell(self, **values: Any) -> Any:
        """The method's own result for one cell, as if it had been called on that cell alone.

        Parameters
        ----------
        **values
            One value for every axis (``lam=0.8, alpha=0.2``); ``cell=i`` for a list grid.

        Returns
        -------
        Result
            The method's result type, with a runs axis of ``runs``.
        """
        index = self._index(values)
        needed = [
            f.name
            for f in dataclasses.fields(self.result_type)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        ]
        dropped = [name for name in needed if name not in self.fields and name not in self.static]
        if dropped:
            raise ValueError(
                f"cell() rebuilds the whole {self.result_type.__name__}, but this sweep kept "
                f"only {', '.join(self.fields)} (fields=...); read them with sweep[name]"
            )
        flat = int(np.ravel_multi_index(index, self.shape))
        per_run = {name: array[index] for name, array in self.fields.items()}
        params = dict(self.static.get("params", {}))
        params.update(self.cells[flat])
        rest = {k: v for k, v in self.static.items() if k != "params"}
        return self.result_type(**rest, **per_run, params=params)

    def _index(self, values: Mapping[str, Any]) -> tuple[int, ...]:
        if set(values) != set(self.axes):
            raise ValueError(
                f"cell() needs exactly one value for each axis ({', '.join(self.axes)}), "
                f"got {', '.join(values) or 'none'}"
            )
        index = []
        for name, choices in self.axes.items():
            matches = [i for i, v in enumerate(choices) if _same(v, values[name])]
            if not matches:
                raise ValueError(f"{name}={values[name]!r} is not on the grid: {choices}")
            index.append(matches[0])
        return tuple(index)

    def __repr__(self) -> str:
        """``SweepResult(method: axes, runs)``."""
        axes = ", ".join(f"{name} x{len(values)}" for name, values in self.axes.items())
        return f"SweepResult({self.method}: {axes}, {self.runs} runs, {len(self.chunks)} chunks)"


def sweep(
    method: Callable[..., Any] | str,
    env: Any,
    *,
    grid: Mapping[str, Sequence[Any]] | Sequence[Mapping[str, Any]],
    runs: int,
    rng: RNGLike = None,
    executor: concurrent.futures.Executor | None = None,
    store: str | os.PathLike[str] | None = None,
    chunk: int | None = None,
    progress: bool = False,
    fields: Sequence[str] | None = None,
    **fixed: Any,
) -> SweepResult:
    """Run ``method`` on ``env`` at every setting of ``grid``, ``runs`` runs each.

    Parameters
    ----------
    method : callable or str
        A learning method (``rl.td.prediction``) or its command-line name (``"td-prediction"``).
    env : FiniteMDP, bandit problem or simulator
        The problem, passed to every call (it must pickle for a process pool or Dask).
    grid : mapping of str to sequence, or sequence of mappings
        ``{"alpha": [...], "lam": [...]}``: the Cartesian product, in this order, is the study;
        or a list of cells (``[{"lam": 0, "alpha": 0.1}, ...]``) for an irregular study.
    runs : int
        Independent runs per cell.
    rng : None, int or numpy.random.Generator
        The sweep's randomness; each chunk's stream is spawned from it (see the module notes).
    executor : concurrent.futures.Executor, optional
        Where the chunks run (``ProcessPoolExecutor()``, ``Client(...).get_executor()``); in
        this process, one after another, by default.
    store : path, optional
        A directory where each finished chunk is written at once; rerunning the same sweep
        loads them and computes only the rest. A store of another sweep is refused.
    chunk : int, optional
        Cells packed into one call (when the method takes the swept parameters per run); by
        default as many as keep a call at about ``RUNS_PER_CALL`` runs.
    progress : bool
        Show a progress bar over the cells.
    fields : sequence of str, optional
        Keep only these per-run fields of the method's result (``("returns",)``), dropped in
        the worker as each chunk finishes: a large study then holds what it plots, not every
        run's ``Q``. :meth:`SweepResult.cell` needs them all. All by default.
    **fixed
        The method's other keyword arguments, the same in every cell (``policy=pi``,
        ``episodes=100``).

    Returns
    -------
    SweepResult
        Every per-run field with the grid's axes in front.
    """
    plan = _plan(method, env, grid, runs, rng, chunk, fixed, fields)
    folder = _open_store(store, plan) if store is not None else None
    done = {bounds: _load_chunk(folder, bounds) for bounds in _stored(folder, plan)}
    pending = [bounds for bounds in plan.chunks if bounds not in done]
    bar = _progress_bar(progress, len(plan.cells), sum(b - a for a, b in done))
    try:
        for bounds, outcome in _play(plan, pending, executor):
            if folder is not None:
                _save_chunk(folder, bounds, outcome)
            done[bounds] = outcome
            if bar is not None:
                bar.update(bounds[1] - bounds[0])
    finally:
        if bar is not None:
            bar.close()
    return _assemble(plan, done, seed_of(rng))


# ---------------------------------------------------------------------------- the plan


def _plan(
    method: Callable[..., Any] | str,
    env: Any,
    grid: Any,
    runs: int,
    rng: RNGLike,
    chunk: int | None,
    fixed: dict[str, Any],
    fields: Sequence[str] | None = None,
) -> _Plan:
    from rlbook._validation import check_count, check_rng

    function = _method(method)
    runs = check_count("runs", runs)
    axes, cells = _cells(grid)
    _check_names(function, axes, cells, fixed)
    per_run = set(getattr(function, "per_run", ()))
    swept = {name for cell in cells for name in cell}
    packed = swept <= per_run
    if chunk is None:
        chunk = max(1, RUNS_PER_CALL // runs) if packed else 1
    chunk = check_count("chunk", chunk) if packed else 1
    bounds = [(a, min(a + chunk, len(cells))) for a in range(0, len(cells), chunk)]
    entropy = _entropy(rng, check_rng)
    shape = tuple(len(values) for values in axes.values())
    keep = None if fields is None else _check_fields(function, fields)
    return _Plan(
        function, env, axes, shape, cells, bounds, packed, runs, entropy, dict(fixed), keep
    )


def _check_fields(function: Callable[..., Any], fields: Sequence[str]) -> tuple[str, ...]:
    """``fields`` as a tuple, each a field of the method's result type, or a ValueError."""
    if isinstance(fields, str):
        fields = [fields]
    keep = tuple(str(name) for name in fields)
    if not keep:
        raise ValueError("fields is empty: name the result fields to keep, or leave it None")
    try:  # the result type, from the method's annotations (else checked on the results)
        result_type = typing.get_type_hints(function).get("return")
    except Exception:
        result_type = None
    if isinstance(result_type, type) and dataclasses.is_dataclass(result_type):
        arrays = {f.name for f in dataclasses.fields(result_type) if "ndarray" in str(f.type)}
        known = [name for name in sorted(arrays) if name not in STATIC_FIELDS]
        for name in keep:
            if name not in known:
                raise ValueError(
                    f"{function.__name__} results have no field {name!r}"
                    f"{did_you_mean(name, known)}; they have {', '.join(known)}"
                )
    return keep


def _method(method: Callable[..., Any] | str) -> Callable[..., Any]:
    if isinstance(method, str):
        from rlbook.cli import catalogue

        return catalogue.get(method).load()
    if not callable(method):
        raise TypeError(f"method must be a function such as rl.td.sarsa, got {method!r}")
    return method


def _cells(grid: Any) -> tuple[dict[str, list[Any]], list[dict[str, Any]]]:
    """The axes and the cells (row-major) of a grid."""
    if isinstance(grid, Mapping):
        if not grid:
            raise ValueError("grid is empty: give at least one parameter and its values")
        axes = {}
        for name, values in grid.items():
            values = _values(name, values)
            if not values:
                raise ValueError(f"grid: {name} has no values")
            axes[str(name)] = values
        cells = [dict(zip(axes, combo, strict=True)) for combo in itertools.product(*axes.values())]
        return axes, cells
    if isinstance(grid, (str, bytes)) or not isinstance(grid, Iterable):
        raise TypeError("grid must map parameter names to lists of values, or be a list of dicts")
    cells = [dict(cell) for cell in grid if isinstance(cell, Mapping)]
    if len(cells) != len(list(grid)):
        raise TypeError("a list grid must hold one dict of settings per cell")
    if not cells:
        raise ValueError("grid is empty: give at least one cell")
    names = set(cells[0])
    if any(set(cell) != names for cell in cells):
        raise ValueError("every cell of a list grid must set the same parameters")
    return {"cell": list(range(len(cells)))}, cells


def _values(name: str, values: Any) -> list[Any]:
    if isinstance(values, (str, bytes)) or np.ndim(values) == 0:
        return [values]
    return list(np.asarray(values).tolist() if isinstance(values, np.ndarray) else values)


def _check_names(
    function: Callable[..., Any],
    axes: Mapping[str, list[Any]],
    cells: list[dict[str, Any]],
    fixed: Mapping[str, Any],
) -> None:
    parameters = inspect.signature(function).parameters
    accepted = [name for name in parameters if name not in ("runs", "rng")]
    for name in [*cells[0], *fixed]:
        if name in ("runs", "rng"):
            raise ValueError(f"{name} is an argument of sweep itself, not a grid or fixed one")
        if name not in parameters:
            raise ValueError(
                f"{function.__name__} has no parameter {name!r}{did_you_mean(name, accepted)}"
            )
    both = set(cells[0]) & set(fixed)
    if both:
        raise ValueError(f"{', '.join(sorted(both))} is both swept and fixed")


def _entropy(rng: RNGLike, check_rng: Callable[[RNGLike], np.random.Generator]) -> int:
    seed = seed_of(rng)
    if seed is not None:
        return seed
    if isinstance(rng, np.random.SeedSequence):
        return int(rng.generate_state(4, np.uint32).view(np.uint64)[0])
    generator = check_rng(rng)  # a Generator: draw the sweep's root from it
    return int(generator.integers(2**63))


# ---------------------------------------------------------------------------- playing chunks


def _play(
    plan: _Plan, pending: list[tuple[int, int]], executor: concurrent.futures.Executor | None
) -> Iterable[tuple[tuple[int, int], dict[str, Any]]]:
    tasks = [(plan.method, plan.env, plan.cells[a:b], plan.packed, plan.runs,
              (plan.entropy, a, b), plan.fixed, plan.keep) for a, b in pending]  # fmt: skip
    if executor is None:
        for bounds, task in zip(pending, tasks, strict=True):
            yield bounds, _run_chunk(*task)
        return
    futures = {
        executor.submit(_run_chunk, *task): bounds
        for bounds, task in zip(pending, tasks, strict=True)
    }
    try:
        for future in concurrent.futures.as_completed(futures):
            yield futures[future], future.result()
    finally:
        for future in futures:
            future.cancel()


def _run_chunk(
    method: Callable[..., Any],
    env: Any,
    cells: list[dict[str, Any]],
    packed: bool,
    runs: int,
    key: tuple[int, int, int],
    fixed: dict[str, Any],
    keep: tuple[str, ...] | None = None,
) -> dict[str, Any]:
    """Play cells ``key[1]:key[2]`` and return their per-run fields (cells, runs, ...)."""
    entropy, a, b = key
    rng = np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=(a, b)))
    if packed:
        settings = {name: np.repeat([cell[name] for cell in cells], runs) for name in cells[0]}
        result = method(env, runs=len(cells) * runs, rng=rng, **fixed, **settings)
        per_run, static = _split(result, len(cells) * runs)
        per_run = {k: v.reshape(len(cells), runs, *v.shape[1:]) for k, v in per_run.items()}
    else:
        (cell,) = cells
        result = method(env, runs=runs, rng=rng, **fixed, **cell)
        per_run, static = _split(result, runs)
        per_run = {k: v[None] for k, v in per_run.items()}
    if keep is not None:
        missing = [name for name in keep if name not in per_run]
        if missing:
            raise ValueError(f"fields: {', '.join(missing)} is not a per-run field of the result")
        per_run = {name: per_run[name] for name in keep}
    static["params"] = {k: v for k, v in static.get("params", {}).items() if k not in cells[0]}
    return {"per_run": per_run, "static": static, "type": _qualified_name(type(result))}


def _split(result: Any, runs: int) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """A result's fields: those with a leading runs axis, and the rest."""
    if not isinstance(result, Result):
        raise TypeError(f"the method returned {type(result).__name__}, not an rlbook result")
    per_run, static = {}, {}
    for field in dataclasses.fields(result):
        value = getattr(result, field.name)
        is_run = isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == runs
        if is_run and field.name not in STATIC_FIELDS:
            per_run[field.name] = np.array(value)
        elif field.name != "seed":
            static[field.name] = value
    return per_run, static


def _assemble(
    plan: _Plan, done: Mapping[tuple[int, int], dict[str, Any]], seed: int | None
) -> SweepResult:
    first = done[plan.chunks[0]]
    fields = {
        name: np.concatenate([done[b]["per_run"][name] for b in plan.chunks]).reshape(
            *plan.shape, *first["per_run"][name].shape[1:]
        )
        for name in first["per_run"]
    }
    for array in fields.values():
        array.flags.writeable = False
    return SweepResult(
        method=str(first["static"].get("method", plan.method.__name__)),
        axes=plan.axes,
        cells=plan.cells,
        runs=plan.runs,
        fields=fields,
        static=first["static"],
        result_type=_load_type(first["type"]),
        entropy=plan.entropy,
        chunks=plan.chunks,
        seed=seed,
    )


# ---------------------------------------------------------------------------- the store


def _open_store(store: str | os.PathLike[str], plan: _Plan) -> Path:
    folder = Path(store)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"store {folder} is a file, not a directory")
    identity = plan.identity()
    manifest = folder / "sweep.json"
    if manifest.exists():
        try:
            recorded = json.loads(manifest.read_text())
        except (OSError, ValueError) as error:
            raise ValueError(f"store {folder}: sweep.json is unreadable ({error})") from None
        differs = [key for key in identity if recorded.get(key) != identity[key]]
        if differs:
            raise ValueError(
                f"store {folder} holds a different sweep (its {', '.join(differs)} differ); "
                "use another directory or delete this one"
            )
    elif folder.exists() and any(folder.iterdir()):
        raise ValueError(f"store {folder} is a non-empty directory without a sweep.json")
    else:
        folder.mkdir(parents=True, exist_ok=True)
        write_bytes(manifest, json.dumps(identity, indent=1).encode())
    return folder


def _chunk_path(folder: Path, bounds: tuple[int, int]) -> Path:
    return folder / f"chunk-{bounds[0]:06d}-{bounds[1]:06d}.pickle"


def _stored(folder: Path | None, plan: _Plan) -> list[tuple[int, int]]:
    if folder is None:
        return []
    return [bounds for bounds in plan.chunks if _chunk_path(folder, bounds).exists()]


def _save_chunk(folder: Path, bounds: tuple[int, int], outcome: dict[str, Any]) -> None:
    write_bytes(_chunk_path(folder, bounds), pickle.dumps(outcome, protocol=4))


def _load_chunk(folder: Path | None, bounds: tuple[int, int]) -> dict[str, Any]:
    assert folder is not None  # only called for stored chunks
    path = _chunk_path(folder, bounds)
    try:
        outcome: dict[str, Any] = pickle.loads(path.read_bytes())  # our own file
    except Exception as error:  # a damaged chunk: say which file, do not mix it in
        raise ValueError(f"store chunk {path} is unreadable ({error}); delete it") from None
    return outcome


# ---------------------------------------------------------------------------- helpers


def _progress_bar(progress: bool, total: int, initial: int) -> Any:
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, unit="cell", desc="sweep")


def _qualified_name(obj: Any) -> str:
    return f"{obj.__module__}.{obj.__qualname__}"


def _load_type(name: str) -> type:
    module, _, qualname = name.rpartition(".")
    result_type: type = getattr(importlib.import_module(module), qualname)
    return result_type


def _same(a: Any, b: Any) -> bool:
    try:
        return bool(np.all(np.asarray(a) == np.asarray(b))) and np.shape(a) == np.shape(b)
    except (TypeError, ValueError):
        return False


def _fingerprint(value: Any) -> str:
    """A short digest that changes whenever ``value`` does (for the store's identity)."""
    digest = hashlib.sha256()
    _feed(digest, value)
    return digest.hexdigest()[:16]


def _feed(digest: Any, value: Any) -> None:
    if isinstance(value, np.ndarray):
        digest.update(f"array{value.dtype.str}{value.shape}".encode())
        digest.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, Mapping):
        for key in sorted(value, key=str):
            digest.update(f"key{key!r}".encode())
            _feed(digest, value[key])
    elif isinstance(value, (list, tuple)):
        digest.update(f"seq{len(value)}".encode())
        for item in value:
            _feed(digest, item)
    elif value is None or isinstance(value, (bool, int, float, complex, str, np.generic)):
        digest.update(repr(value).encode())
    elif callable(value) and hasattr(value, "__qualname__"):
        digest.update(_qualified_name(value).encode())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        digest.update(type(value).__qualname__.encode())
        for field in dataclasses.fields(value):
            if field.init:
                _feed(digest, getattr(value, field.name))
    else:
        digest.update(pickle.dumps(value, protocol=4))


__getattr__, __dir__ = namespace(__name__, __all__)
