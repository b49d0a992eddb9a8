"""``python -m aeromanip``: the command line."""

from aeromanip.cli.main import app

app(prog_name="aeromanip")
