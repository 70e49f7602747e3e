"""`python -m btcbr.cli ...`: the same as the `btcbr` script (tests run it in a subprocess)."""

import sys

try:
    from btcbr.cli import main
except KeyboardInterrupt:  # Ctrl-C before btcbr has even loaded
    print("btcbr: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
