"""Every command's --help shows its own description, word for word (rich markup must not eat a
"[table]" of the scenario files)."""

import re

import pytest
import typer.main
from typer.testing import CliRunner

from aeromanip.cli.main import app


def _commands(cmd, path=()):
    for name, sub in getattr(cmd, "commands", {}).items():
        yield from _commands(sub, (*path, name))
    if path and not getattr(cmd, "commands", None):
        yield path, cmd


COMMANDS = list(_commands(typer.main.get_command(app)))


def _words(text):
    return re.sub(r"[\s│╭╮╰╯─]+", " ", text).strip()


@pytest.mark.parametrize("path,cmd", COMMANDS, ids=[" ".join(p) for p, _ in COMMANDS])
def test_help_shows_the_description(path, cmd):
    res = CliRunner().invoke(app, [*path, "--help"], env={"COLUMNS": "100", "TERM": "dumb"})
    assert res.exit_code == 0, res.output
    for paragraph in cmd.help.split("\n\n"):
        assert _words(paragraph) in _words(res.output)
