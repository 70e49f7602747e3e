"""`python -m btcbr.cli ...`: the same as the `btcbr` script (tests run it in a subprocess)."""

import sys

from btcbr.cli import main

sys.exit(main())
