"""Reading a TOML data file (house, user profiles, synonyms, features) with one-line errors.

Every file problem becomes the caller's `BtcbrError` subclass naming the file (and the line, for
syntax errors); what the content must be is for the caller to check.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

from btcbr.core.errors import BtcbrError


def read_toml(path: str | Path, error: type[BtcbrError], what: str, todo: str,
              missing: str = "") -> tuple[dict[str, Any], str]:
    """The parsed file and its text. `what` names the file for people ("world file"); when it
    is missing the error says `missing` (default "no such <what>") and `todo`."""
    where = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
        return tomllib.loads(text), text
    except FileNotFoundError:
        raise error(missing or f"no such {what}", todo, path=where) from None
    except IsADirectoryError:
        raise error(f"is a folder, not a {what}", todo, path=where) from None
    except UnicodeDecodeError:
        raise error(f"the {what} is not UTF-8 text", "save it as UTF-8", path=where) from None
    except OSError as exc:
        raise error(f"cannot read the {what} ({exc.strerror})", "check the file",
                    path=where) from None
    except tomllib.TOMLDecodeError as exc:
        line = re.search(r"at line (\d+)", str(exc))
        raise error(f"not valid TOML ({exc})", "fix the TOML syntax", path=where,
                    line=int(line.group(1)) if line else None) from None
