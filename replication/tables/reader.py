"""Reading ``paper_tables.yaml`` safely: bounded in size, depth and alias expansion, strict
about duplicate keys, and with YAML 1.2's reading of exponent numbers."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from ..excerpt import excerpt
from ..files import read_regular
from .fields import TablesError

#: Bounds checked before the YAML is built, so that a hostile file is refused in one line, fast:
#: its size, how deep it nests, how many values its aliases expand to, and the longest value.
#: The shipped file is 11 kB, 6 levels deep, about 550 values, its longest text 367 characters.
MAX_YAML_BYTES = 2**20
MAX_YAML_DEPTH = 32
MAX_YAML_NODES = 100_000
MAX_YAML_SCALAR = 4000


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe YAML loader that rejects duplicate mapping keys (PyYAML keeps the last silently)."""


def _construct_unique_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str | int | float | bool | type(None)):
            raise TablesError(
                f"line {key_node.start_mark.line + 1}: a key must be a plain name, got a "
                f"{type(key).__name__} {excerpt(key)}; write the key as text"
            )
        if key in seen:
            raise TablesError(
                f"line {key_node.start_mark.line + 1}: duplicate key {excerpt(key)}; keep only one"
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping
)
# YAML 1.1 (PyYAML) reads 1.6411e4 as a string: it wants a dot and a signed exponent. Read every
# plain decimal with an exponent as a number, as YAML 1.2 and every other reader do.
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


# YAML 1.1 (PyYAML) reads 1:30 as 90 (base 60), 010 as 8 (octal), 0b11 as 3 and 1_000 as 1000;
# YAML 1.2 and every other reader take them as text. Either reading silently changes a number,
# so such a value is refused; these resolvers are tried before PyYAML's int and float.
_AMBIGUOUS_TAG = "tag:replication,2024:ambiguous-number"
_AMBIGUOUS = re.compile(r"""^[-+]?(?:[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?
                            |0[0-7_]+|0b[01_]+
                            |\.?[0-9][0-9.]*_[0-9_.]*(?:[eE][-+]?[0-9]+)?)$""", re.X)
for _first in "-+0123456789.":
    _UniqueKeyLoader.yaml_implicit_resolvers.setdefault(_first, []).insert(
        0, (_AMBIGUOUS_TAG, _AMBIGUOUS))


def _refuse_ambiguous(loader, node):
    raise TablesError(f"line {node.start_mark.line + 1}: {excerpt(node.value)} is a number in "
                      "YAML 1.1 (base 60, octal, binary or with underscores) and text in YAML "
                      "1.2; write it as a plain decimal (90, 8, 1000), or quote it as text")


_UniqueKeyLoader.add_constructor(_AMBIGUOUS_TAG, _refuse_ambiguous)


def _check_shape(text: str, path) -> None:
    """Refuse, before building anything, YAML too deep, too long a value, or an alias bomb.

    Walks the parser's events (which neither recurse nor expand aliases) counting the values
    each anchor stands for, so a 400-byte file whose aliases expand to 10^9 values is refused
    in milliseconds instead of taking minutes and gigabytes.
    """
    sizes: dict[str, int] = {}
    stack: list[list] = []  # [anchor, values so far] of each open mapping or sequence
    total = 0

    def add(n, mark):
        nonlocal total
        total += n
        if stack:
            stack[-1][1] += n
        if total > MAX_YAML_NODES:
            raise TablesError(f"{path}: line {mark.line + 1}: aliases expand to more than "
                              f"{MAX_YAML_NODES} values (an alias bomb?); write the values out")

    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        mark = event.start_mark
        if isinstance(event, yaml.CollectionStartEvent):
            if len(stack) >= MAX_YAML_DEPTH:
                raise TablesError(f"{path}: line {mark.line + 1}: nested deeper than "
                                  f"{MAX_YAML_DEPTH} levels; the tables are at most 6 deep")
            stack.append([event.anchor, 1])
        elif isinstance(event, yaml.CollectionEndEvent):
            anchor, n = stack.pop()
            if anchor is not None:
                sizes[anchor] = n
            total -= n  # counted again, as a whole, by add()
            add(n, mark)
        elif isinstance(event, yaml.ScalarEvent):
            if len(event.value) > MAX_YAML_SCALAR:
                raise TablesError(f"{path}: line {mark.line + 1}: a value of {len(event.value)} "
                                  f"characters ({event.value[:20]!r}...); values are at most "
                                  f"{MAX_YAML_SCALAR}")
            if event.anchor is not None:
                sizes[event.anchor] = 1
            add(1, mark)
        elif isinstance(event, yaml.AliasEvent):
            add(sizes.get(event.anchor, 1), mark)


def read_yaml(path: Path | str) -> Any:
    """The document at ``path`` as plain Python values, after the checks above.

    Raises
    ------
    TablesError
        The file cannot be read, is too large, is not UTF-8, is too deep or an alias bomb, has
        a duplicate key, or is not YAML; one line naming the file and where.
    """
    path = Path(path)
    try:
        data = read_regular(path, MAX_YAML_BYTES)
    except OSError as exc:
        raise TablesError(f"{path}: cannot be read ({exc.strerror}); pass an existing YAML file") from None
    if len(data) > MAX_YAML_BYTES:
        raise TablesError(f"{path}: larger than {MAX_YAML_BYTES} bytes; the tables are about "
                          "11 kB, so this is not a paper_tables.yaml")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise TablesError(f"{path}: line {line}: byte 0x{data[exc.start]:02x} is not UTF-8; save "
                          "the file as UTF-8") from None
    try:
        _check_shape(text, path)
        raw = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown position"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise TablesError(f"{path}: not valid YAML at {where}: {problem}") from None
    return raw
