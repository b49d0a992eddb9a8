"""Every code block of the README runs as written.

A block is taken with the HTML comment on the line before its fence, if any
(``<!-- readme: WORD [argument] -->``), which says how it is checked:

* python, no comment: run in a fresh namespace, in a folder holding a copy of ``examples/``;
* python, ``continue``: run in the namespace the block before it left;
* python, ``script``: run as ``__main__`` in a fresh interpreter (code that starts processes);
* python, ``imports (reason)``: only its import lines run, the rest is compiled (code that needs
  a machine this one is not, named by the reason);
* toml, no comment: a whole scenario, read by the TOML reader (``scenario_from_toml``);
* toml, ``file PATH``: the same text as the shipped scenario file PATH, which is loaded;
* toml, ``over PATH``: tables to merge over the scenario file PATH, loaded together;
* bash, no comment: each ``aeromanip`` command line names a command and options that exist
  (its ``--help`` lists them); the commands themselves run in the CLI tests.
"""

import ast
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
BLOCK = re.compile(r"(?:^<!-- readme: (?P<how>[^>]*?) -->\n)?^```(?P<lang>\w+)\n(?P<code>.*?)^```", re.S | re.M)


def blocks():
    text = README.read_text()
    out = []
    for m in BLOCK.finditer(text):
        line = text[: m.start("lang")].count("\n") + 1
        out.append((line, m.group("lang"), (m.group("how") or "").strip(), m.group("code")))
    return out


BLOCKS = blocks()
_namespaces: dict[int, dict] = {}


def _id(block):
    line, lang, how, _ = block
    return f"{lang}@{line}" + (f"-{how.split()[0]}" if how else "")


def test_every_block_is_checked_and_directives_are_known():
    known = {"python": {"", "continue", "script", "imports"}, "toml": {"", "file", "over"}, "bash": {""}}
    for line, lang, how, _ in BLOCKS:
        assert lang in known, f"README line {line}: a ```{lang} block has no check (known: {sorted(known)})"
        word = how.split()[0] if how else ""
        assert word in known[lang], f"README line {line}: unknown directive '{how}' for ```{lang}"
        if word == "imports":
            assert "(" in how, f"README line {line}: 'imports' needs the reason in parentheses"
    assert sum(lang == "python" for _, lang, _, _ in BLOCKS) >= 8


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    shutil.copytree(ROOT / "examples", d / "examples")
    return d


PY = [b for b in BLOCKS if b[1] == "python"]


@pytest.mark.parametrize("block", PY, ids=[_id(b) for b in PY])
def test_python_block_runs(block, workdir, monkeypatch):
    line, _, how, code = block
    word = how.split()[0] if how else ""
    monkeypatch.chdir(workdir)
    compiled = compile(code, f"README.md:{line}", "exec")
    if word == "imports":
        tree = ast.parse(code)
        imports = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
        assert imports, f"README line {line}: an 'imports' block with no import"
        exec(compile(ast.Module(imports, []), f"README.md:{line}", "exec"), {})
        return
    if word == "script":
        script = workdir / f"readme_{line}.py"
        script.write_text(code)
        proc = subprocess.run([sys.executable, str(script)], cwd=workdir, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, f"README line {line} as a script:\n{proc.stderr[-3000:]}"
        return
    if word == "continue":
        before = [b for b in PY if b[0] < line]
        assert before, f"README line {line}: 'continue' with no block before it"
        namespace = _namespaces.get(before[-1][0])
        assert namespace is not None, f"README line {line}: the block before it did not run"
    else:
        namespace = {"__name__": "readme"}
    exec(compiled, namespace)
    _namespaces[line] = namespace


TOML = [b for b in BLOCKS if b[1] == "toml"]


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for key, value in over.items():
        out[key] = _merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def _shipped(path: str) -> Path:
    p = ROOT / path
    if not p.exists():
        from aeromanip.experiment import shipped_scenario

        p = shipped_scenario(Path(path).stem)
    assert p.exists(), f"README names {path}, which does not exist"
    return p


@pytest.mark.parametrize("block", TOML, ids=[_id(b) for b in TOML])
def test_toml_block_loads(block, tmp_path):
    from aeromanip import load_scenario
    from aeromanip.experiment import scenario_from_toml

    line, _, how, code = block
    word, _, arg = how.partition(" ")
    data = tomllib.loads(code)
    if word == "file":
        shipped = _shipped(arg)
        assert code == shipped.read_text().split("\n", 1)[1] or code == shipped.read_text(), (
            f"README line {line}: the block is not the text of {arg}")
        load_scenario(shipped)
        return
    if word == "over":
        base = _shipped(arg)
        scenario_from_toml(_merge(tomllib.loads(base.read_text()), data), f"README.md:{line}", str(base.parent))
        return
    scenario_from_toml(data, f"README.md:{line}", str(tmp_path))


BASH = [b for b in BLOCKS if b[1] == "bash"]


@pytest.mark.parametrize("block", BASH, ids=[_id(b) for b in BASH])
def test_bash_block_names_real_commands_and_options(block):
    from typer.testing import CliRunner

    from aeromanip.cli.main import app

    line, _, _, code = block
    runner = CliRunner()
    for command in re.findall(r"(?:^|&& |\.venv/bin/)aeromanip ([^\n#&]*)", code, re.M):
        words = command.split()
        leading = [w for w in words[: next((i for i, w in enumerate(words) if w.startswith("-")), len(words))]]
        help_ = runner.invoke(app, [*leading, "--help"], terminal_width=200)
        assert help_.exit_code == 0, f"README line {line}: 'aeromanip {command.strip()}': {help_.output}"
        for option in (w.split("=")[0] for w in words if w.startswith("--")):
            assert option in help_.output, f"README line {line}: 'aeromanip {' '.join(leading)}' has no option {option}"
