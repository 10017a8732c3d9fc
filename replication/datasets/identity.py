"""A run's identity: the hash of its spec, and the fingerprint of the code that produces it.

A dataset is reused when the ``spec_hash`` it stores equals :func:`spec_hash` of the spec that
would produce it; a spec names the code that produces it through :func:`code_fingerprint`, so
new code never reuses an old result.  :func:`legacy_spec` maps a spec back across the one
identity change this package has made (code fingerprints of raw bytes, YADE engines without
their name), so that datasets written before it are carried across instead of rerun.
"""

from __future__ import annotations

import ast
import hashlib
import io
import json
import math
import tokenize
from collections.abc import Mapping
from pathlib import Path

import numpy as np

_REPO = Path(__file__).resolve().parents[2]


def _jsonable(value):
    """Turn numpy scalars/arrays, tuples, paths and dataclass-free containers into JSON types."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"spec value {value!r} is not finite; specs must be finite numbers")
    return value


def canonical_json(spec: Mapping) -> str:
    """The canonical JSON text of a spec: sorted keys, no whitespace, finite numbers only."""
    return json.dumps(_jsonable(spec), sort_keys=True, separators=(",", ":"), allow_nan=False)


def spec_hash(spec: Mapping) -> str:
    """sha256 (hex) of the spec's canonical JSON: the run's identity and cache key."""
    return hashlib.sha256(canonical_json(spec).encode("utf-8")).hexdigest()


def code_text(source: str) -> str:
    """Python source without its comments, docstrings, blank lines and trailing blanks.

    What :func:`code_fingerprint` hashes, so that editing a comment or a docstring leaves a
    dataset's identity as it was, while any change to the code itself changes it.  Comments are
    the tokenizer's ``COMMENT`` tokens; docstrings the first string statement of a module, class
    or function (``ast``); both are stable across Python releases, unlike the token stream.
    """
    lines = source.splitlines()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            row, col = tok.start
            lines[row - 1] = lines[row - 1][:col]
    drop = set()
    for node in ast.walk(ast.parse(source)):
        body = getattr(node, "body", None)
        if (isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            drop.update(range(body[0].lineno, body[0].end_lineno + 1))
    kept = (line.rstrip() for k, line in enumerate(lines, 1) if k not in drop)
    return "\n".join(line for line in kept if line)


#: :func:`code_text` of each source this process fingerprinted, by the sha256 of its bytes
#: (by content, so an edited file is read afresh).
_CODE_TEXT: dict[bytes, str] = {}


def _cached_code_text(data: bytes) -> str:
    """:func:`code_text` of the UTF-8 source ``data``, computed once per content."""
    key = hashlib.sha256(data).digest()
    if key not in _CODE_TEXT:
        _CODE_TEXT[key] = code_text(data.decode("utf-8"))
    return _CODE_TEXT[key]


#: Each fingerprint this process computed, with the fingerprint of the same files' raw bytes,
#: the rule of datasets written before code_text: :func:`legacy_spec` maps one to the other.
_BYTE_FINGERPRINTS: dict[str, str] = {}


def code_fingerprint(*roots: Path | str) -> str:
    """sha256 (first 16 hex digits) of the code of the Python sources under ``roots``.

    Put it in a run's spec so that a change to the code that produces a dataset changes the
    dataset's identity, and an old result is never reused for new code (a cache by content).
    Each file counts by its :func:`code_text`, so comments and docstrings do not count.
    """
    digest, raw = hashlib.sha256(), hashlib.sha256()
    for root in roots:
        root = Path(root)
        if not root.is_absolute():
            root = _REPO / root
        if not root.exists():
            raise FileNotFoundError(f"{root}: no such source file or folder to fingerprint")
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for file in files:
            name = (file.relative_to(root).as_posix() if root.is_dir() else file.name).encode()
            data = file.read_bytes()
            for d, body in ((digest, _cached_code_text(data).encode()), (raw, data)):
                d.update(name)
                d.update(b"\0")
                d.update(body)
    out = digest.hexdigest()[:16]
    _BYTE_FINGERPRINTS[out] = raw.hexdigest()[:16]
    return out


#: The identity change :func:`legacy_spec` undoes, in words.
IDENTITY_CHANGE = ("the identity change (code fingerprints of code text, engine name and "
                   "release in every DEM spec)")


#: The fields of the one engine block that, before the identity change, was written as its own
#: options alone: YADE's (``EngineOptions.to_json`` of a YADE scene; the only engine with
#: options of its own then and now).  A block of exactly these fields loses its name and release.
LEGACY_ENGINE_BLOCK = frozenset({"name", "version", "n_size_classes", "fixer_period"})
#: What a block of :data:`LEGACY_ENGINE_BLOCK` was written without.
LEGACY_DROPPED = ("name", "version")


def legacy_spec(spec):
    """The spec as it was written before this package's identity change: code fingerprints of
    raw bytes (not :func:`code_text`), and a YADE scene's engine as its options alone (no
    engine name or release; a block of the fields :data:`LEGACY_ENGINE_BLOCK`, recognised by
    them).  A dataset whose stored spec is this one holds the same runs of the same code, and
    is carried across (:func:`dataset_problem`) instead of rerun."""
    if isinstance(spec, Mapping):
        out = {k: legacy_spec(v) for k, v in spec.items()}
        if set(out) == LEGACY_ENGINE_BLOCK:
            for key in LEGACY_DROPPED:
                out.pop(key)
        return out
    if isinstance(spec, list | tuple):
        return [legacy_spec(v) for v in spec]
    if isinstance(spec, str):
        return _BYTE_FINGERPRINTS.get(spec, spec)
    return spec
