"""One registry type for everything rlbook knows by name.

Environments (:data:`rlbook.envs.ENVIRONMENTS`), bandit problems
(:data:`rlbook.bandits.PROBLEMS`), the command line's algorithms
(:data:`rlbook.cli.catalogue.ALGORITHMS`) and the figures (:func:`rlbook.figures.registry`)
are each a :class:`Registry`: a frozen table name -> entry, built once from a constant tuple
(nothing fills it at import time, nothing changes it later). It answers the four questions
every caller asks: which names there are, the entry of a name (a ``ValueError`` with a "did you
mean" for a typo), a one-line description, and, for builders, the object built with keyword
options that are checked against the builder's signature.

>>> def gridworld(*, size: int = 4) -> str:
...     '''A size x size grid (Example 4.1).'''
...     return f"{size}x{size}"
>>> grids = Registry("grid", [("gridworld", gridworld)])
>>> grids.names(), grids.describe("gridworld"), grids.make("gridworld", size=5)
(['gridworld'], 'A size x size grid (Example 4.1).', '5x5')
>>> grids.get("gridwrld")
Traceback (most recent call last):
...
ValueError: unknown grid 'gridwrld' (did you mean 'gridworld'?); choose from gridworld
>>> grids.make("gridworld", sise=5)
Traceback (most recent call last):
...
ValueError: grid 'gridworld' has no option 'sise' (did you mean 'size'?); its options are size
"""

from __future__ import annotations

import dataclasses
import inspect
import types
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any, Generic, TypeVar

from rlbook._validation import did_you_mean, unknown_name

E = TypeVar("E")

#: How alike a typo and a name must be (difflib's ratio) for "did you mean". Names are
#: suggested more strictly than ``_validation.did_you_mean``'s 0.5, at which 'bogus' would
#: suggest 'figures'; option keywords (short: 'pj' for 'ph') keep the looser match.
CLOSE = 0.6


def unknown(kind: str, name: str, choices: Iterable[str]) -> ValueError:
    """The error for an unknown name: what was given, a close name if any, every choice.

    This is :func:`rlbook._validation.unknown_name`'s message with a suggestion only when a
    choice is at least ``CLOSE`` alike.

    Parameters
    ----------
    kind : str
        What the name names, for the message ("environment", "figure", ...).
    name : str
        The name that was given.
    choices : iterable of str
        Every valid name.

    Returns
    -------
    ValueError
        To be raised by the caller.
    """
    return unknown_name(kind, name, choices, cutoff=CLOSE)


def first_line(function: Callable[..., Any], default: str) -> str:
    """The first line of ``function``'s docstring, or ``default`` when it has none.

    Parameters
    ----------
    function : callable
        A builder or an algorithm.
    default : str
        What to say for a function without a docstring.

    Returns
    -------
    str
        One line.
    """
    doc = inspect.getdoc(function)
    return doc.splitlines()[0] if doc else default


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class Registry(Generic[E]):
    """A frozen table of named entries, in the order they were given.

    It reads like a mapping (``name in registry``, ``registry[name]``, ``len``, iteration over
    the names, ``items()``), but it is not a :class:`collections.abc.Mapping`: ``get(name)``
    and ``registry[name]`` raise a ``ValueError`` with a "did you mean" for an unknown name,
    because here an unknown name is a user's typo, not a missing key.

    Parameters
    ----------
    kind : str
        What the entries are, for messages ("environment", "bandit problem", ...).
    entries : iterable of (str, entry)
        The names and their entries; a name may appear only once.
    builder : callable, optional
        ``builder(entry)`` gives the function the entry stands for, whose keywords are its
        options (e.g. importing an environment's builder on first use); by default the
        entries are themselves the functions, or the registry has no :meth:`make`.
    summary : callable, optional
        ``summary(entry)`` gives the one-line description; by default the first line of the
        builder's docstring.
    """

    kind: str
    entries: Iterable[tuple[str, E]]
    builder: Callable[[E], Callable[..., Any]] | None = None
    summary: Callable[[E], str] | None = None
    _table: Mapping[str, E] = dataclasses.field(init=False)

    def __post_init__(self) -> None:
        pairs = tuple(self.entries)
        table: dict[str, E] = {}
        for name, entry in pairs:
            if name in table:
                raise ValueError(f"{self.kind} {name!r} is registered twice")
            table[name] = entry
        object.__setattr__(self, "entries", pairs)
        object.__setattr__(self, "_table", types.MappingProxyType(table))

    def __repr__(self) -> str:
        """``Registry('kind': n entries)``."""
        return f"Registry({self.kind!r}: {len(self)} entries)"

    def __contains__(self, name: object) -> bool:
        """Whether ``name`` is registered."""
        return name in self._table

    def __iter__(self) -> Iterator[str]:
        """The names, in order."""
        return iter(self._table)

    def __len__(self) -> int:
        """The number of entries."""
        return len(self._table)

    def __getitem__(self, name: str) -> E:
        """The entry called ``name``, as :meth:`get`."""
        return self.get(name)

    def items(self) -> list[tuple[str, E]]:
        """The names and their entries, in order.

        Returns
        -------
        list of (str, entry)
            One pair per entry.
        """
        return list(self._table.items())

    def names(self) -> list[str]:
        """The registered names, in order.

        Returns
        -------
        list of str
            One name per entry.
        """
        return list(self._table)

    def get(self, name: str) -> E:
        """The entry called ``name``.

        Parameters
        ----------
        name : str
            A registered name, one of :meth:`names`.

        Returns
        -------
        entry
            What was registered under ``name``.

        Raises
        ------
        ValueError
            For an unknown name, with a "did you mean" when a name is close.
        """
        if name not in self._table:
            raise unknown(self.kind, name, self._table)
        return self._table[name]

    def select(self, keep: Callable[[E], bool]) -> Registry[E]:
        """The registry of the entries for which ``keep(entry)`` is true, in order.

        Parameters
        ----------
        keep : callable
            ``keep(entry) -> bool``.

        Returns
        -------
        Registry
            Of the same kind, builder and summary.
        """
        chosen = [(name, entry) for name, entry in self._table.items() if keep(entry)]
        return Registry(self.kind, chosen, builder=self.builder, summary=self.summary)

    def function(self, name: str) -> Callable[..., Any]:
        """The function that entry ``name`` stands for (its keywords are the options).

        Parameters
        ----------
        name : str
            A registered name, one of :meth:`names`.

        Returns
        -------
        callable
            ``builder(entry)``, or the entry itself when the registry has no builder.
        """
        entry = self.get(name)
        if self.builder is not None:
            return self.builder(entry)
        if not callable(entry):
            raise TypeError(f"{self.kind} {name!r} is not a function and has no builder")
        return entry

    def describe(self, name: str) -> str:
        """One line saying what entry ``name`` is.

        Parameters
        ----------
        name : str
            A registered name, one of :meth:`names`.

        Returns
        -------
        str
            ``summary(entry)``, or the first line of the function's docstring (``name``
            itself when it has none).
        """
        if self.summary is not None:
            return self.summary(self.get(name))
        return first_line(self.function(name), name)

    def make(self, name: str, **options: Any) -> Any:
        """Call the function of entry ``name`` with its keyword ``options``.

        Parameters
        ----------
        name : str
            A registered name, one of :meth:`names`.
        **options
            Keyword arguments of the function; each must be one of its parameters (unless it
            takes ``**kwargs``).

        Returns
        -------
        object
            What the function returns (an environment, a bandit problem, a figure).

        Raises
        ------
        ValueError
            With a "did you mean" for an unknown name or option.
        """
        function = self.function(name)
        parameters = inspect.signature(function).parameters
        kinds = {p.kind for p in parameters.values()}
        if inspect.Parameter.VAR_KEYWORD not in kinds:
            allowed = [
                key
                for key, p in parameters.items()
                if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
            ]
            for key in options:
                if key not in allowed:
                    raise ValueError(
                        f"{self.kind} {name!r} has no option {key!r}"
                        f"{did_you_mean(key, allowed)}; "
                        f"its options are {', '.join(allowed) or 'none'}"
                    )
        return function(**options)
