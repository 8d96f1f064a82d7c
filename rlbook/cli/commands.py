"""The ``rlbook`` command: list, solve, run and figures.

``rlbook run ALGO --env NAME`` and ``rlbook solve ALGO --env NAME`` take their options from
the keyword-only parameters of the algorithm's function (see :mod:`rlbook.cli.catalogue`), so a
new algorithm gets a command line without any change here. Errors print one line on stderr
and exit with status 2.
"""

from __future__ import annotations

import argparse
import ast
import inspect
import os
import re
import sys
from collections.abc import Callable, Collection, Mapping, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
from tqdm.auto import tqdm

from rlbook import __version__, envs
from rlbook._registry import unknown
from rlbook.cli import catalogue as algorithms

#: Parameters the command line fills in itself rather than offering as options.
FILLED_IN = {
    "env",
    "mdp",
    "policy",
    "target",
    "behavior",
    "rng",
    "V0",
    "history",
    "problem",
    "progress",
}


class UsageError(ValueError):
    """A mistake on the command line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line on stderr, status 2
        match = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if match:
            choices = [c.strip(" '") for c in match.group(2).split(",")]
            raise unknown("choice", match.group(1), choices)
        raise UsageError(f"{message} (see '{self.prog} --help')")


# ---------------------------------------------------------------------- options from signatures
def _doc_parameters(function: Callable[..., Any]) -> dict[str, str]:
    """The first sentence of each parameter's description in a numpydoc docstring."""
    doc = inspect.getdoc(function) or ""
    found: dict[str, str] = {}
    match = re.search(r"Parameters\n-+\n(.*?)(\n\n[A-Z][a-z]+\n-+|\Z)", doc, re.S)
    if not match:
        return found
    entry: list[str] = []  # the names of the entry being read (``cmap, title : str``)
    for line in match.group(1).splitlines():
        if line and not line.startswith(" "):
            entry = [one.strip() for one in line.split(":")[0].split(",")]
            for one in entry:
                found[one] = ""
        elif entry and line.strip():
            for one in entry:
                if not found[one]:
                    found[one] = line.strip().split(". ")[0].rstrip(".")
    return found


def _tuple_of_numbers(text: str) -> tuple[float, ...]:
    """Parse ``"0.3,0.4"`` (or ``"(0.3, 0.4)"``) into a tuple of numbers."""
    try:
        values = ast.literal_eval(text if "," in text else text + ",")
        values = tuple(values) if isinstance(values, (tuple, list)) else (values,)
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            return values
    except (ValueError, SyntaxError):
        pass
    raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {text!r}")


def _option_type(parameter: inspect.Parameter) -> Callable[[str], Any] | None:
    default = parameter.default
    if isinstance(default, bool):
        return bool
    if isinstance(default, (int, float, str)):
        return type(default)
    if isinstance(default, tuple):
        return _tuple_of_numbers
    annotation = str(parameter.annotation)
    if "Callable" in annotation:
        return None
    for name, kind in (("float", float), ("int", int), ("str", str)):
        if re.search(rf"\b{name}\b", annotation):
            return kind
    return None


def add_signature_options(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    function: Callable[..., Any],
    *,
    defaults: Mapping[str, Any] | None = None,
    prefix: str = "",
    skip: Collection[str] = (),
) -> list[str]:
    """Add ``--name`` options for ``function``'s scalar keyword parameters.

    Parameters
    ----------
    parser : argparse.ArgumentParser or argument group
        The parser (or one of its groups) to add the options to.
    function : callable
        The algorithm or problem builder; its bool, int, float, str and tuple-of-numbers
        keyword parameters become options (except ``FILLED_IN``), each helped by the first
        sentence of its docstring entry.
    defaults : mapping, optional
        Defaults for parameters the function leaves without one.
    prefix : str
        Prefix of the ``dest`` names (so a problem's options stay apart from the method's).
    skip : collection of str
        Parameter names to leave out (options already taken).

    Returns
    -------
    list of str
        The names of the parameters that got an option, in signature order.
    """
    help_text = _doc_parameters(function)
    defaults = defaults or {}
    added = []
    keyword = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    for name, parameter in inspect.signature(function).parameters.items():
        if parameter.kind not in keyword or name in FILLED_IN or name in skip:
            continue
        kind = _option_type(parameter)
        if kind is None and isinstance(defaults.get(name), (bool, int, float, str)):
            kind = type(defaults[name])  # e.g. an epsilon that may also be a schedule
        if kind is None:
            continue
        flag = "--" + name.replace("_", "-")
        default = None if parameter.default is inspect.Parameter.empty else parameter.default
        default = defaults.get(name, default)
        text = help_text.get(name) or name
        if kind is bool:
            action: Any = argparse.BooleanOptionalAction
            parser.add_argument(flag, dest=prefix + name, action=action, default=default, help=text)
        else:
            metavar = "X,Y,..." if kind is _tuple_of_numbers else name.upper()
            parser.add_argument(
                flag, dest=prefix + name, type=kind, default=default, help=text, metavar=metavar
            )
        added.append(name)
    return added


def _env_options(pairs: Sequence[str]) -> dict[str, Any]:
    options = {}
    for pair in pairs:
        if "=" not in pair:
            raise UsageError(f"--env-opt expects KEY=VALUE, got {pair!r}")
        key, text = pair.split("=", 1)
        try:
            options[key.strip().replace("-", "_")] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            options[key.strip().replace("-", "_")] = text
    return options


def _show_progress(enabled: bool | None) -> bool:
    """``--progress``/``--no-progress``, or by default whether stderr is a terminal.

    Bars only on a terminal keep pipes, tests and CI logs clean.
    """
    return sys.stderr.isatty() if enabled is None else enabled


class _Progress:
    """A progress bar on stderr (``tqdm.auto``), fed as ``progress(done, total)``.

    That is the callback the bandit methods take (the learning methods take
    ``progress=True`` and draw their own). The bar is made on the first call, so a command
    that reports no progress draws none.
    """

    def __init__(self, label: str, unit: str, enabled: bool) -> None:
        self.label, self.unit, self.enabled = label, unit, enabled
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = tqdm(
                total=total,
                desc=self.label,
                unit=self.unit,
                file=sys.stderr,
                disable=not self.enabled,
                dynamic_ncols=True,
            )
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


# ---------------------------------------------------------------------- commands
def _cmd_list(args: argparse.Namespace) -> int:
    from rlbook import bandits

    what = args.what or "all"
    if what in ("envs", "all"):
        print("Environments (rlbook solve ALGO --env NAME):")
        for name in envs.names():
            print(f"  {name:24s} {envs.describe(name)}")
        print("Bandit problems (rlbook run METHOD --env NAME):")
        for name in bandits.names():
            print(f"  {name:24s} {bandits.describe(name)}")
    if what in ("algorithms", "all"):
        print("Algorithms (rlbook run ALGO --env NAME):")
        for name, algorithm in algorithms.ALGORITHMS.items():
            print(f"  {name:24s} {algorithm.summary}")
    if what in ("figures", "all"):
        from rlbook import figures

        print("Figures (rlbook figures NAME):")
        declared = figures.registry()
        for name in declared:
            print(f"  {name:32s} {declared.describe(name)}")
    return 0


ENV_PREFIX = "env:"


def _algorithm_parser(
    command: str, algorithm: algorithms.Algorithm, env: str | None
) -> argparse.ArgumentParser:
    function = algorithm.load()
    parser = _Parser(
        prog=f"rlbook {command} {algorithm.name}",
        description=algorithm.summary,
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    default_env = algorithm.defaults.get("env")
    parser.add_argument(
        "--env",
        required=default_env is None,
        default=default_env,
        help="the problem: rlbook list envs",
    )
    parser.add_argument(
        "--env-opt",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an option of the problem, e.g. --env-opt ph=0.25 (repeatable)",
    )
    taken = add_signature_options(parser, function, defaults=algorithm.defaults)
    if "rng" in inspect.signature(function).parameters:
        parser.add_argument("--seed", type=int, default=0, help="seed of the random generator")
    parser.add_argument("--json", metavar="PATH", help="write the results as JSON")
    parser.add_argument("--plot", metavar="PATH", help="save a picture of the results")
    _add_progress_option(parser)
    if env is not None:
        group = parser.add_argument_group(f"options of {env}")
        add_signature_options(
            group,
            algorithm.problems.function(env),
            prefix=ENV_PREFIX,
            skip={*taken, "seed", "json", "plot", "env", "progress"},
        )
    return parser


def _call(
    algorithm: algorithms.Algorithm, options: argparse.Namespace
) -> tuple[Any, Any, dict[str, Any], tuple[np.ndarray, ...]]:
    """Build the problem and run the algorithm: (problem, result, its kwargs, its policies)."""
    function = algorithm.load()
    env_kwargs = _env_options(options.env_opt)
    for key, value in vars(options).items():
        if key.startswith(ENV_PREFIX) and value is not None:
            env_kwargs.setdefault(key[len(ENV_PREFIX) :], value)
    problem = algorithm.problems.make(options.env, **env_kwargs)
    params = inspect.signature(function).parameters
    kwargs = {
        k: v
        for k, v in vars(options).items()
        if k in params and k not in FILLED_IN and v is not None
    }
    if "rng" in params:
        kwargs["rng"] = options.seed
    show = _show_progress(options.show_progress)
    bar = _Progress(algorithm.name, "step", show)
    if "progress" in params:  # a callback for the bandit methods, a flag for the others
        kwargs["progress"] = bar if algorithm.kind == "bandit" else show
    policies = _policies(algorithm.policy, problem)
    try:
        return problem, function(problem, *policies, **kwargs), kwargs, policies
    finally:
        bar.close()


def _policies(which: str | None, mdp: Any) -> tuple[np.ndarray, ...]:
    """The policies passed to a method that evaluates one (``Algorithm.policy``)."""
    from rlbook import dp
    from rlbook import policy as pol

    if which is None:
        return ()
    if which == "uniform":
        return (pol.uniform(mdp),)
    if which == "optimal-from-uniform":  # off-policy: learn an optimal policy's values
        Q = np.where(mdp.allowed, dp.value_iteration(mdp).Q, -np.inf)
        target = np.eye(mdp.n_actions)[Q.argmax(axis=1)]  # deterministic, first best action
        return target, pol.uniform(mdp)
    raise ValueError(f"unknown policy choice {which!r} in the algorithm catalogue")


def _cmd_algorithm(args: argparse.Namespace, kind: str | None) -> int:
    from rlbook.cli.report import Run, report

    algorithm = algorithms.get(args.algorithm, kind)
    pre = _Parser(add_help=False)
    pre.add_argument("--env", default=algorithm.defaults.get("env"))
    env = pre.parse_known_args(args.options)[0].env
    if env is not None:
        algorithm.problems.get(env)  # an unknown name is a ValueError with "did you mean"
    options = _algorithm_parser(args.command, algorithm, env).parse_args(args.options)
    problem, result, kwargs, policies = _call(algorithm, options)
    evaluated = policies[0] if policies else None
    run = Run(
        algorithm, options.env, problem, result, kwargs, options.json, options.plot, evaluated
    )
    report(run)
    return 0


def _cmd_figures(args: argparse.Namespace) -> int:
    from rlbook import figures

    declared = figures.registry()
    for name in args.names:
        declared.get(name)  # an unknown name is a ValueError with "did you mean"
    chosen = args.names or declared.names()
    disable = not _show_progress(args.show_progress)
    bar = tqdm(chosen, unit="figure", file=sys.stderr, disable=disable, dynamic_ncols=True)
    for name in bar:
        bar.set_description_str(name)
        record = figures.save(name, args.out, quick=args.quick)
        # through the bar, which clears itself from the terminal around the line
        bar.write(f"{Path(args.out) / (name + '.png')}  ({record['seconds']} s)", file=sys.stdout)
    bar.close()
    print(f"gallery: {Path(args.out) / 'README.md'}")
    return 0


def _add_progress_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--progress",
        dest="show_progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="a progress bar on stderr (default: only when stderr is a terminal)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser (its sub-commands parse their algorithm's options later).

    Returns
    -------
    argparse.ArgumentParser
        The ``rlbook`` parser with its ``list``, ``solve``, ``run`` and ``figures`` commands.
    """
    parser = _Parser(
        prog="rlbook",
        description="rlbook: the working code of a reinforcement-learning course.",
    )
    parser.add_argument("--version", action="version", version=f"rlbook {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    listing = sub.add_parser("list", help="list environments, algorithms or figures")
    listing.add_argument("what", nargs="?", choices=["envs", "algorithms", "figures"])
    for command, text in (
        ("solve", "solve an MDP by dynamic programming (rlbook list algorithms)"),
        ("run", "run an algorithm on an environment; 'rlbook run ALGO --help' for options"),
    ):
        p = sub.add_parser(command, help=text, description=text)
        p.add_argument("algorithm")
        p.add_argument("options", nargs=argparse.REMAINDER)
    figs = sub.add_parser("figures", help="regenerate the course figures and their gallery")
    figs.add_argument("names", nargs="*", metavar="NAME", help="figures to make (default: all)")
    figs.add_argument("--quick", action="store_true", help="small sizes, for a quick look")
    figs.add_argument("--out", default="figures", help="output folder (default: figures)")
    _add_progress_option(figs)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for any error in the input).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        The exit status: 0 on success, 2 for an error in the input, 130 if interrupted.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
        if args.command == "list":
            return _cmd_list(args)
        if args.command == "figures":
            return _cmd_figures(args)
        kind = "dp" if args.command == "solve" else None
        return _cmd_algorithm(args, kind)
    except (ValueError, TypeError) as error:
        message = " ".join(str(error).split())
        print(f"rlbook: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rlbook: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at exit
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
