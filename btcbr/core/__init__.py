"""What every stage shares: the Robot protocol, results, statuses, errors, name and TOML checks.

The lowest layer: it imports nothing else from btcbr, so every stage may import it and no stage
needs another stage's innards for a shared type (docs/architecture.md, the layering rule). Import
from the submodules (`btcbr.core.robot`, `.results`, `.status`, `.errors`, `.names`,
`.tomlfile`); this file stays empty so importing one of them stays cheap.
"""
