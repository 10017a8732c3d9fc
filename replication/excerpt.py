"""Short, safe quotes of bad values for one-line error messages.

An error names the value it refuses, but a value can be a 10 MB string or a structure that YAML
aliases expand to millions of nodes: :func:`excerpt` quotes at most about ``limit`` characters,
built by :mod:`reprlib` so that the cost does not grow with the value's size.
"""

from __future__ import annotations

import reprlib

#: Characters of a bad value an error message quotes.
LIMIT = 60

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxdict, _REPR.maxlist, _REPR.maxtuple, _REPR.maxset = 3, 4, 4, 4, 4
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = LIMIT


def excerpt(value, limit: int = LIMIT) -> str:
    """A ``repr`` of ``value`` of at most about ``limit`` characters, saying what was cut.

    Examples
    --------
    >>> excerpt("x" * 10_000)
    "'xxxxxxxxxxxxxxxxxxxxxxxxxxx...xxxxxxxxxxxxxxxxxxxxxxxxxxxx' (10000 characters)"
    >>> excerpt([1, 2])
    '[1, 2]'
    >>> excerpt(10**500)
    'an integer of 501 digits'
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 3 * limit:
        digits = len(str(value)) if value.bit_length() < 10_000 else int(value.bit_length() * 0.30103) + 1
        return f"an integer of {'about ' if value.bit_length() >= 10_000 else ''}{digits} digits"
    try:
        text = _REPR.repr(value)
    except (ValueError, RecursionError):
        return f"a {type(value).__name__} too large to quote"
    if len(text) > 2 * limit:
        text = text[:limit] + "..."
    if isinstance(value, str | bytes) and len(value) > limit:
        text += f" ({len(value)} characters)"
    return text
