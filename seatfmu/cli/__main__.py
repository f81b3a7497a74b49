"""``python -m seatfmu.cli``: the ``seatfmu`` command."""

import sys

from . import main

sys.exit(main())
