"""``python -m helpers``: the complete project, headless (see helpers/cli.py)."""

import sys

from helpers.cli import main

sys.exit(main())
