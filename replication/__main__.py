"""``python -m replication``: see :mod:`replication.cli`."""

import sys

from .cli import main

sys.exit(main())
