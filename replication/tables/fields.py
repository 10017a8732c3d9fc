"""Validating one field of ``paper_tables.yaml``: each check names the YAML path it rejects.

Every function takes the parsed node and its dotted YAML path and returns the value, or raises
:class:`TablesError` with one line naming the path, the value and what was expected.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

from ..excerpt import excerpt

TOP = "<top level>"  # the path of the document itself in error messages
#: Every number of the tables lies within these magnitudes (the widest, k_n and mm radii, span
#: about 1e-2 to 1e7); beyond them a value is a typo or a unit slip, and products of such
#: values overflow (a pair factor of 1e400 became inf and a "-100 %" row that passed as valid).
MIN_MAGNITUDE, MAX_MAGNITUDE = 1e-12, 1e12


class TablesError(ValueError):
    """A malformed ``paper_tables.yaml``; the message is one line naming path, value and fix."""


def join(path: str, key: str) -> str:
    """The dotted YAML path of ``key`` inside ``path``."""
    return key if path == TOP else f"{path}.{key}"


def mapping(node: Any, path: str, required: tuple[str, ...], optional: tuple[str, ...] = ()):
    """``node``, a mapping with every ``required`` key and no key outside ``optional``."""
    if not isinstance(node, Mapping):
        raise TablesError(f"{path}: must be a mapping with keys {list(required)}, got {excerpt(node)}")
    allowed = set(required) | set(optional)
    for key in node:
        if key not in allowed:
            raise TablesError(
                f"{join(path, str(key))}: unknown key; expected one of {sorted(allowed)}"
            )
    for key in required:
        if key not in node:
            raise TablesError(
                f"{join(path, key)}: missing; add it (see the shipped paper_tables.yaml)"
            )
    return node


def number(node: Any, path: str, unit: str, *, positive: bool = True) -> float:
    """``node`` as a finite float in ``unit``: > 0 (``positive``) or >= 0, within the magnitudes."""
    if isinstance(node, bool) or not isinstance(node, int | float):
        hint = ""
        if isinstance(node, str) and re.fullmatch(r"\s*[-+]?[\d.]+[eE][-+]?\d+\s*", node):
            hint = " (quoted? write it unquoted, e.g. 1.6411e+4)"
        raise TablesError(f"{path}: must be a number in {unit}, got {excerpt(node)}{hint}")
    try:
        value = float(node)
    except OverflowError:  # an integer past 1.8e308
        value = math.inf
    if not math.isfinite(value):
        raise TablesError(f"{path}: must be a finite number in {unit}, got {excerpt(node)}")
    if positive and value <= 0:
        raise TablesError(f"{path}: must be > 0 {unit}, got {excerpt(node)}")
    if not positive and value < 0:
        raise TablesError(f"{path}: must be >= 0 {unit}, got {excerpt(node)}")
    magnitude(value, node, path, unit)
    return value


def magnitude(value: float, node: Any, path: str, unit: str = "") -> None:
    """Refuse a nonzero ``value`` outside ``MIN_MAGNITUDE`` to ``MAX_MAGNITUDE``."""
    if value != 0 and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
        raise TablesError(f"{path}: {value:g} {unit} is outside {MIN_MAGNITUDE:g} to "
                          f"{MAX_MAGNITUDE:g}, where every table value lies; check the value "
                          "and its unit")


def integer(node: Any, path: str, *, minimum: int = 1) -> int:
    """``node``, an integer (not a bool) of at least ``minimum``."""
    if isinstance(node, bool) or not isinstance(node, int):
        raise TablesError(f"{path}: must be an integer, got {excerpt(node)}")
    if node < minimum:
        raise TablesError(f"{path}: must be >= {minimum}, got {excerpt(node)}")
    return node


def string(node: Any, path: str, choices: tuple[str, ...] | None = None) -> str:
    """``node``, a non-empty string, one of ``choices`` when they are given."""
    if not isinstance(node, str) or not node.strip():
        raise TablesError(f"{path}: must be a non-empty string, got {excerpt(node)}")
    if choices is not None and node not in choices:
        raise TablesError(f"{path}: must be one of {list(choices)}, got {excerpt(node)}")
    return node


def sequence(node: Any, path: str, length: int | None, what: str) -> list:
    """``node``, a non-empty list of ``length`` entries (any length for ``None``) of ``what``."""
    if not isinstance(node, list):
        raise TablesError(f"{path}: must be a list of {what}, got {excerpt(node)}")
    if length is not None and len(node) != length:
        raise TablesError(f"{path}: must have {length} entries ({what}), got {len(node)}")
    if not node:
        raise TablesError(f"{path}: must not be empty ({what})")
    return node


def big_small(node: Any, path: str, unit: str, scale: float) -> tuple[float, float]:
    """``[big, small]`` in ``unit``, each times ``scale`` (to SI)."""
    pair = sequence(node, path, 2, f"[big, small] in {unit}")
    return tuple(number(v, f"{path}[{i}]", unit) * scale for i, v in enumerate(pair))


#: A pair factor as the paper prints it: "4", "4/3" or "sqrt(3)".
FACTOR_PATTERN = re.compile(r"^\s*(?:(\d+(?:\.\d*)?)\s*(?:/\s*(\d+(?:\.\d*)?))?|sqrt\((\d+(?:\.\d*)?)\))\s*$")


def factor(node: Any, path: str) -> float:
    """Parse a pair factor written as the paper prints it: "4", "4/3", "16/9" or "sqrt(3)"."""
    if isinstance(node, float) and not isinstance(node, bool):
        text = repr(node)
    elif isinstance(node, int) and not isinstance(node, bool):
        text = str(node) if node.bit_length() < 1100 else "inf"  # str() stops at 4300 digits
    else:
        text = node
    match = FACTOR_PATTERN.match(text) if isinstance(text, str) and len(text) < 1000 else None
    if match is None:
        raise TablesError(f"{path}: must be a number, 'a/b' or 'sqrt(a)', got {excerpt(node)}")
    num, den, root = match.groups()
    if den is not None and float(den) == 0:
        raise TablesError(f"{path}: {excerpt(node)} divides by zero; write a/b with b > 0")
    value = math.sqrt(float(root)) if root is not None else float(num) / float(den or 1)
    if not math.isfinite(value):
        raise TablesError(f"{path}: must be a finite number, got {excerpt(node)}")
    if value <= 0:
        raise TablesError(f"{path}: must be > 0, got {excerpt(node)}")
    magnitude(value, node, path)
    return value
