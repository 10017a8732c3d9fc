"""Strict command-line options: each given once, numbers spelled plainly, errors on one line.

argparse alone keeps the last of a repeated option (``--g 3.71 --g 9.81`` planned q = 1),
reads ``9_81`` as 981 (Python's ``float``), and prints a usage block before its error.  The
:class:`Parser` here refuses a repeated single-valued option, reads numbers with
:func:`rft_model.inputs.number_from_text`, records which options were given (so a command can
refuse one that does not apply to it) and reports every error in one line, exit status 2.
"""

from __future__ import annotations

import argparse
import sys

from rft_model.inputs import number_from_text

#: The attribute of a parsed namespace that holds the destinations given on the command line.
GIVEN = "_given"


def real(text: str) -> float:
    """An argparse ``type``: a plain decimal number (``9.81``, ``2e-3``; not ``9_81``)."""
    try:
        return number_from_text(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def whole(text: str) -> int:
    """An argparse ``type``: a plain whole number (``12``; not ``1_2`` or ``12.0``)."""
    try:
        return number_from_text(text, integer=True)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def given(args: argparse.Namespace) -> dict:
    """``{destination: option as typed}`` of the options given on the command line."""
    return getattr(args, GIVEN, {})


def _record(namespace, dest: str, option_string) -> dict:
    seen = getattr(namespace, GIVEN, None)
    if seen is None:
        seen = {}
        setattr(namespace, GIVEN, seen)
    if option_string is not None:
        seen[dest] = option_string
    return seen


class _Once(argparse._StoreAction):
    """``store``, refusing the option a second time (argparse keeps the last silently)."""

    def __call__(self, parser, namespace, values, option_string=None):
        if option_string is not None and self.dest in given(namespace):
            parser.error(f"{option_string}: given twice ({getattr(namespace, self.dest)!r} and "
                         f"{values!r}); give it once")
        _record(namespace, self.dest, option_string)
        super().__call__(parser, namespace, values, option_string)


class _Flag(argparse._StoreTrueAction):
    """``store_true`` that records that the flag was given."""

    def __call__(self, parser, namespace, values, option_string=None):
        _record(namespace, self.dest, option_string)
        super().__call__(parser, namespace, values, option_string)


class _Append(argparse._AppendAction):
    """``append`` that records that the option was given."""

    def __call__(self, parser, namespace, values, option_string=None):
        _record(namespace, self.dest, option_string)
        super().__call__(parser, namespace, values, option_string)


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose single-valued options may be given once, and whose errors
    are one line: ``error: PROG: MESSAGE``, exit status 2."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.register("action", None, _Once)
        self.register("action", "store", _Once)
        self.register("action", "store_true", _Flag)
        self.register("action", "append", _Append)

    def error(self, message):
        print(f"error: {self.prog}: {' '.join(message.split())}", file=sys.stderr)
        sys.exit(2)


def refuse_unless(args: argparse.Namespace, names, applies: bool, why: str, error) -> None:
    """Raise ``error`` naming the first option of ``names`` given when it does not apply.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    names : iterable of str
        Destinations of the options concerned (``"bend"``, ``"ranks"``).
    applies : bool
        Whether they apply to what the rest of the command line asks for.
    why : str
        Why not, and the fix, for the message.
    error : type
        The exception to raise (one line: the option, its value, why).
    """
    if applies:
        return
    for name in names:
        if name in given(args):
            raise error(f"{given(args)[name]} {getattr(args, name)!r}: {why}")
