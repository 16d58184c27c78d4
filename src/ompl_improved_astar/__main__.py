"""``python -m ompl_improved_astar`` is the ``ompl-improved-astar`` command."""

import sys

from .cli import main

sys.exit(main())
