"""Messages for names that do not exist: what was asked, the closest matches, and every choice."""

from __future__ import annotations

import difflib
from typing import Iterable


def unknown_name_message(what: str, name: str, choices: Iterable[str]) -> str:
    """``unknown local planner 'dwa'; did you mean 'dwb'? choose one of: dwb, teb``."""
    options = sorted(set(choices))
    close = difflib.get_close_matches(name, options, n=3, cutoff=0.5)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    listing = ", ".join(options) if options else "(none registered)"
    return f"unknown {what} {name!r}{hint}; choose one of: {listing}"
