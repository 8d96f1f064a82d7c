"""The ``rlbook`` command: ``list``, ``solve``, ``run`` and ``figures``.

:mod:`rlbook.cli.commands` builds the parser and runs the commands,
:mod:`rlbook.cli.catalogue` names the algorithms it knows, and :mod:`rlbook.cli.report`
prints, saves and draws what a run returns.
"""

from rlbook.cli.commands import main

__all__ = ["main"]
