"""Every command README.md and docs/ quote still parses, so that the docs cannot go stale.

A quoted command is a ``replication ...`` or ``python -m replication ...`` line of a code
block or a code span.  A bare subcommand, or one with placeholders (``T``, ``N``, ``[...]``,
``a|b``, ``...``), is a template: its subcommand's ``--help`` must exit 0 and every option it
names must be one of the subcommand's.  Any other must parse whole with the command line's own
parser (nothing is run): every option and value it names must exist.
"""
import argparse
import re
import shlex
from pathlib import Path

import pytest

from replication import cli

REPO = Path(__file__).resolve().parents[1]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
PREFIX = re.compile(r"^(?:\$ )?(?:python3? -m )?replication (?=[a-z])")
#: A token that stands for a value to fill in, not a value.
PLACEHOLDER = re.compile(r"^[A-Z][A-Z_]*$|^--?\w[\w-]*=[A-Z]|[\[\]|]|\.\.\.|<|^[A-Z]+=")


def _lines(text: str):
    """Candidate command lines: code blocks (continuations joined) and code spans."""
    for block in re.findall(r"```.*?\n(.*?)```", text, re.S) + re.findall(
            r"(?m)((?:^    .*\n)+)", text):
        yield from re.sub(r"\\\n\s*", " ", block).splitlines()
    yield from re.findall(r"`([^`\n]+)`", text)


def quoted_commands():
    out = []
    for page in PAGES:
        for line in _lines(page.read_text()):
            line = line.strip()
            if not PREFIX.match(line):
                continue
            line = re.split(r"\s+#\s", line)[0]  # a trailing comment
            line = re.split(r"\s(?:\d?>|&|\||;)", line)[0]  # redirections, pipes, background
            words = shlex.split(PREFIX.sub("", line))
            out.append((page.name, words))
    return out


COMMANDS = quoted_commands()


def test_no_page_quotes_a_module_as_a_command():
    """``python -m replication.<module>`` runs nothing: the modules carry no command line."""
    quoted = [(p.name, m) for p in PAGES
              for m in re.findall(r"python3? -m replication\.[\w.]+", p.read_text())]
    assert not quoted


def test_the_docs_quote_commands():
    assert len(COMMANDS) >= 20 and {p for p, _ in COMMANDS} >= {"README.md"}


@pytest.mark.parametrize("page,words", COMMANDS, ids=[f"{p}:{' '.join(w)}" for p, w in COMMANDS])
def test_a_quoted_command_parses(page, words, capsys):
    parser = cli._parser()
    if len(words) == 1 or any(PLACEHOLDER.search(w) for w in words):
        with pytest.raises(SystemExit) as done:
            parser.parse_args([words[0], "--help"])
        assert done.value.code == 0, f"{page}: `replication {words[0]}` is no command"
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        known = sub.choices[words[0]]._option_string_actions
        named = {m for w in words for m in re.findall(r"(?<![\w-])--[a-z][\w-]*", w)}
        assert named <= set(known), f"{page}: `replication {words[0]}` has no {named - set(known)}"
        return
    try:
        parser.parse_args(words)
    except SystemExit as exc:
        err = capsys.readouterr().err
        pytest.fail(f"{page}: `replication {' '.join(words)}` does not parse (exit {exc.code}): "
                    f"{err.strip()}")
