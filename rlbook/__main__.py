"""``python -m rlbook`` is the ``rlbook`` command."""

import sys

from rlbook.cli.commands import main

sys.exit(main())
