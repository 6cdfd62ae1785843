"""``python -m vrpc.cli``: the ``vrpc`` command."""

import sys

from vrpc.cli import main

sys.exit(main())
