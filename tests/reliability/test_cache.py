"""The compile cache heals: a damaged entry of any kind costs one rebuild and one warning naming
it, never a crash; an unusable cache folder or a broken compiler falls back with one warning;
concurrent builds of one function both succeed; leftovers of killed builds are cleaned."""

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import pytest
from typer.testing import CliRunner

from aeromanip import compiled
from aeromanip.cli.main import app

# Compiles ``sq`` twice in a fresh process (a damaged library may crash the process that loads it)
# and prints, for each call, the kind of function returned, its value at 3 and the warnings.
SCRIPT = r"""
import json, sys, warnings
import casadi as ca
from aeromanip import compiled
x = ca.SX.sym("x")
f = ca.Function("sq", [x], [x * x + float(sys.argv[1])])
calls = []
for _ in range(2):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        g = compiled.compile_function(f)
    calls.append({"kind": g.class_name(), "value": float(g(3.0)), "warnings": [str(m.message) for m in w]})
print(json.dumps(calls))
"""


def _cc_wrapper(folder: Path, delay: float = 0.0) -> Path:
    """The system C compiler behind a script that logs every compilation (not ``--version``, nor
    the ``-march=native -###`` query of the CPU target) to ``$BUILD_LOG``, after sleeping ``delay`` seconds."""
    cc = folder / "cc"
    cc.write_text(f'#!/bin/sh\nif [ "$1" != --version ] && [ "$2" != "-###" ]; then echo build >> "$BUILD_LOG"; sleep {delay}; fi\n'
                  f'exec "{shutil.which("cc")}" "$@"\n')
    cc.chmod(0o755)
    return cc


def _builds(log: Path) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


def _run(cache: Path, cc: Path, log: Path, constant: float = 1.0):
    env = {**os.environ, compiled.CACHE_ENV: str(cache), compiled.COMPILE_ENV: "1", "CC": str(cc), "BUILD_LOG": str(log)}
    return subprocess.Popen([sys.executable, "-c", SCRIPT, repr(constant)], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _result(proc):
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, f"exit code {proc.returncode}\n{err}"
    return json.loads(out)


def _entry(cache: Path) -> Path:
    (entry,) = [p for p in cache.iterdir() if not p.name.startswith(compiled.TMP_PREFIX)]
    return entry


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    """(cache holding one good entry of ``sq`` (x^2 + 1), the logging compiler that built it,
    the entry of another function: a valid library exporting another symbol)."""
    root = tmp_path_factory.mktemp("pristine")
    cc = _cc_wrapper(root)
    calls = _result(_run(root / "cache", cc, root / "builds.log"))
    assert [c["kind"] for c in calls] == ["External", "External"] and calls[0]["warnings"] == []
    assert _builds(root / "builds.log") == 1
    _result(_run(root / "other", cc, root / "builds.log", constant=2.0))
    return root / "cache", cc, _entry(root / "other")


def _truncate(lib, _):
    lib.write_bytes(lib.read_bytes()[:3000])


def _empty(lib, _):
    lib.write_bytes(b"")


def _garble(lib, _):
    data = bytearray(lib.read_bytes())
    data[64:4096] = os.urandom(4096 - 64)
    lib.write_bytes(bytes(data))


def _drop_checksum(lib, _):
    lib.with_name(lib.name + ".sha256").unlink()


def _wrong_checksum(lib, _):
    lib.with_name(lib.name + ".sha256").write_text("0" * 64 + "\n")


def _drop_library(lib, _):
    lib.unlink()


def _rehash(lib):
    lib.with_name(lib.name + ".sha256").write_text(hashlib.sha256(lib.read_bytes()).hexdigest() + "\n")


def _garble_header_keep_checksum(lib, _):
    data = bytearray(lib.read_bytes())
    data[0x28:0x40] = b"\xff" * 24  # section header offset and sizes
    lib.write_bytes(bytes(data))
    _rehash(lib)


def _foreign_library(lib, other):
    shutil.copyfile(next(other.glob("*.so")), lib)
    _rehash(lib)


DAMAGE = {
    "truncated": (_truncate, "does not match its checksum", ".so"),
    "empty": (_empty, "does not match its checksum", ".so"),
    "garbled": (_garble, "does not match its checksum", ".so"),
    "missing checksum": (_drop_checksum, "is missing", ".so.sha256"),
    "checksum mismatch": (_wrong_checksum, "does not match its checksum", ".so"),
    "missing library": (_drop_library, "is missing", ".so"),
    "garbled, checksum rewritten": (_garble_header_keep_checksum, "does not export", ".so"),
    "foreign library, checksum rewritten": (_foreign_library, "does not export", ".so"),
}


@pytest.mark.parametrize("damage", DAMAGE)
def test_a_damaged_entry_is_rebuilt_once_with_one_warning(pristine, tmp_path, damage):
    source, cc, other = pristine
    cache = tmp_path / "cache"
    shutil.copytree(source, cache)
    entry = _entry(cache)
    lib = entry / f"{entry.name}.so"
    damage_fn, reason, named = DAMAGE[damage]
    damage_fn(lib, other)
    log = tmp_path / "builds.log"
    first, second = _result(_run(cache, cc, log))
    assert first["kind"] == "External" and first["value"] == 10.0
    (warning,) = first["warnings"]
    assert f"{entry / entry.name}{named} {reason}" in warning and "rebuilding" in warning
    assert second == {"kind": "External", "value": 10.0, "warnings": []}
    assert _builds(log) == 1
    assert (entry / f"{entry.name}.so.sha256").read_text().strip() == hashlib.sha256(lib.read_bytes()).hexdigest()
    assert sorted(p.name for p in cache.iterdir()) == [entry.name]


def test_concurrent_builds_of_one_function_both_succeed(tmp_path):
    # the compiler sleeps, so both processes are building when the first one commits its entry
    cc = _cc_wrapper(tmp_path, delay=1.0)
    cache = tmp_path / "cache"
    log = tmp_path / "builds.log"
    procs = [_run(cache, cc, log) for _ in range(2)]
    for proc in procs:
        calls = _result(proc)
        assert all(c["kind"] == "External" and c["value"] == 10.0 and c["warnings"] == [] for c in calls)
    assert _builds(log) == 2
    entry = _entry(cache)
    assert sorted(p.name for p in cache.iterdir()) == [entry.name]
    assert compiled._problem(entry / f"{entry.name}.so", entry.name) is None


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """Compilation on, an empty cache in tmp_path, and no warning issued yet in this process."""
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    monkeypatch.setenv(compiled.CACHE_ENV, str(tmp_path / "cache"))
    monkeypatch.setattr(compiled, "_warned", set())
    monkeypatch.setattr(compiled, "_cleaned", set())
    monkeypatch.delenv("CC", raising=False)
    x = ca.SX.sym("x")
    return ca.Function("cube", [x], [x**3])


def _compile_with_one_warning(f, recwarn, kind):
    g = compiled.compile_function(f)
    assert g.class_name() == kind and float(g(2.0)) == 8.0
    (w,) = recwarn.list
    assert "\n" not in str(w.message)
    # later functions in the same process fall back silently
    x = ca.SX.sym("x")
    assert float(compiled.compile_function(ca.Function("lin", [x], [2 * x]))(2.0)) == 4.0
    assert len(recwarn.list) == 1
    return str(w.message)


def test_an_unusable_cache_folder_falls_back_to_a_temporary_one(fresh, tmp_path, monkeypatch, recwarn):
    (tmp_path / "file").write_text("")
    bad = tmp_path / "file" / "cache"
    monkeypatch.setenv(compiled.CACHE_ENV, str(bad))
    msg = _compile_with_one_warning(fresh, recwarn, "External")
    assert f"compile cache folder {bad} is unusable" in msg
    fallback = Path(msg.split("caching in ")[1].split()[0])
    assert fallback.is_dir() and fallback.parent == Path(tempfile.gettempdir())


def _script(tmp_path, body: str) -> str:
    cc = tmp_path / "badcc"
    cc.write_text("#!/bin/sh\n" + body)
    cc.chmod(0o755)
    return str(cc)


BROKEN = {
    "missing": (lambda tmp: str(tmp / "no-such-cc"), "no C compiler found ($CC = '{cc}')"),
    "fails on --version": (lambda tmp: _script(tmp, "exit 1\n"), "the C compiler {cc} fails on --version"),
    "fails to compile": (lambda tmp: _script(tmp, '[ "$1" = --version ] && echo fake 1.0 && exit 0\n'
                                                  'echo "fake: error: no" >&2\nexit 3\n'),
                         "with {cc} failed (exit code 3: fake: error: no)"),
    "makes nothing": (lambda tmp: _script(tmp, '[ "$1" = --version ] && echo fake 1.0\nexit 0\n'),
                      "{cc} made no shared library exporting cube_"),
}


@pytest.mark.parametrize("broken", BROKEN)
def test_a_broken_compiler_falls_back_to_the_vm(fresh, tmp_path, monkeypatch, recwarn, broken):
    make, expected = BROKEN[broken]
    cc = make(tmp_path)
    monkeypatch.setenv("CC", cc)
    msg = _compile_with_one_warning(fresh, recwarn, "SXFunction")
    assert expected.format(cc=cc) in msg and msg.endswith("using CasADi's virtual machine, which is slower")
    assert not list((tmp_path / "cache").glob(compiled.TMP_PREFIX + "*"))


def test_leftover_build_folders_are_removed_when_stale(fresh, tmp_path, recwarn):
    cache = tmp_path / "cache"
    old, recent = cache / f"{compiled.TMP_PREFIX}old", cache / f"{compiled.TMP_PREFIX}recent"
    for p in (old, recent):
        p.mkdir(parents=True)
        (p / "half.c").write_text("/* a killed build */")
    hours_ago = time.time() - 2 * compiled.STALE_S
    os.utime(old, (hours_ago, hours_ago))
    assert compiled.compile_function(fresh).class_name() == "External"
    assert not old.exists() and (recent / "half.c").exists()
    assert recwarn.list == []


def test_the_cli_reports_a_fallback_on_one_line(fresh, tmp_path, monkeypatch, short_track):
    cc = tmp_path / "no-such-cc"
    monkeypatch.setenv("CC", str(cc))
    res = CliRunner().invoke(app, ["track", str(short_track(0.2)), "--out", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    assert [line for line in res.output.splitlines() if "warning" in line.lower() or "C compiler" in line] == [
        f"warning: no C compiler found ($CC = '{cc}'): using CasADi's virtual machine, which is slower"]
