"""The four cognitive models (Task, Interaction, Needs, User) as experta rule sets."""

import collections
import collections.abc

# experta 1.9.4 pins frozendict==1.2, which uses `collections.Mapping` (removed in Python 3.10).
# pip cannot override that pin, so put the alias back before experta is first imported.
if not hasattr(collections, "Mapping"):
    collections.Mapping = collections.abc.Mapping  # type: ignore[attr-defined]

import experta  # noqa: E402,F401  (imported here so the shim above always runs first)
