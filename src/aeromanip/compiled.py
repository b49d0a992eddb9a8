"""Generated C for CasADi functions, compiled with the system C compiler and cached on disk.

A function is keyed by its serialized form (which holds everything baked into it: model,
controller, retraction, gains, references, dt, steps), the CasADi and aeromanip versions, the
platform, the compiler (path and version), the compiler flags and the CPU target that
``-march=native`` resolves to. The cache lives in the platform's cache folder, or in
``$AEROMANIP_CACHE_DIR``.

The code is built for this machine's CPU (``-march=native``, where the compiler takes it) without
contracting products and sums into fused multiply-adds (``-ffp-contract=off``), so it computes
exactly what the portable build computes, bit for bit; it is only smaller and faster: with the
3-operand (VEX) encoding of x86-64 the straight-line bodies take about a sixth less code, which
matters once a loop step's body no longer fits the instruction cache.

Each entry is a folder ``<name>/`` holding ``<name>.so`` and ``<name>.so.sha256``; it is built in
a temporary folder and renamed into place whole, so concurrent runs see a complete entry or none.
Before an entry is loaded, its checksum and the exported symbol are verified without loading it
(a damaged library can crash the process in ``dlopen``); a bad entry is removed and rebuilt with
a warning. An unusable cache folder falls back to a temporary one; without a working C compiler
(or with ``AEROMANIP_COMPILE=0``) CasADi's own virtual machine evaluates the function instead.
Each fallback is announced by one warning.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import os
import platform
import shlex
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import uuid
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from importlib.metadata import version

CACHE_ENV = "AEROMANIP_CACHE_DIR"
COMPILE_ENV = "AEROMANIP_COMPILE"
# -O1: as fast as -O2 on these straight-line bodies in a randomized A/B, and -O2 compiles ~40 % longer; no FMA
# contraction (which gcc does from -O2 on with NATIVE): the same results with NATIVE as without
CFLAGS = ["-O1", "-ffp-contract=off", "-fPIC", "-shared"]
NATIVE = "-march=native"
_VALUED = ("--param", "-target-cpu", "-target-feature")  # target options whose value is the next word
TMP_PREFIX = ".tmp-"  # build and trash folders inside the cache folder
STALE_S = 3600.0  # temporary folders older than this are leftovers of killed runs
_warned: set[str] = set()
_cleaned: set[Path] = set()


class _Unusable(Exception):
    """The compiler or the cache cannot be used; the message says why."""


def _warn_once(kind: str, msg: str, stacklevel: int) -> None:
    """Warn with ``msg`` (``stacklevel`` as seen from the caller) unless this process already
    warned of this kind of fallback."""
    if kind not in _warned:
        _warned.add(kind)
        warnings.warn(msg, stacklevel=stacklevel + 1)


def cache_dir() -> Path:
    """Folder of compiled functions: ``$AEROMANIP_CACHE_DIR`` or the platform cache folder."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    from platformdirs import user_cache_dir

    return Path(user_cache_dir("aeromanip"))


def c_compiler() -> list[str] | None:
    """The C compiler command: ``$CC`` (split like a shell word list) or the first of cc, gcc,
    clang on PATH; None if ``$CC`` names no program or none of those is found."""
    if os.environ.get("CC"):
        argv = shlex.split(os.environ["CC"])
        path = shutil.which(argv[0]) if argv else None
        return [path, *argv[1:]] if path else None
    for cand in ("cc", "gcc", "clang"):
        path = shutil.which(cand)
        if path:
            return [path]
    return None


@functools.cache
def compiler_version(argv: tuple[str, ...]) -> str:
    """First line of ``argv --version``; raises _Unusable if the compiler does not answer."""
    try:
        proc = subprocess.run([*argv, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise _Unusable(f"the C compiler {shlex.join(argv)} does not run ({e})") from None
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        raise _Unusable(f"the C compiler {shlex.join(argv)} fails on --version (exit code {proc.returncode})")
    return lines[0]


@functools.cache
def native_target(argv: tuple[str, ...]) -> str | None:
    """The code-generation options ``-march=native`` resolves to for compiler ``argv`` (gcc: the
    ``-m...`` and ``--param`` options its compiler proper receives; clang: ``-target-cpu`` and
    ``-target-feature``), or None if the compiler does not take the flag."""
    try:
        proc = subprocess.run([*argv, NATIVE, "-###", "-x", "c", "-c", os.devnull, "-o", os.devnull],
                              capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if proc.returncode != 0:
        return None
    kept = []
    for line in proc.stderr.splitlines():  # the compiler proper's command line is the one naming the target
        try:
            words = shlex.split(line)
        except ValueError:
            continue
        found = [w for k, w in enumerate(words) if w.startswith("-m") or w in _VALUED or (k and words[k - 1] in _VALUED)]
        if any(w.startswith("-march=") or w == "-target-cpu" for w in found):
            kept = found
    return " ".join(kept) or None


def compile_flags(compiler: list[str]) -> list[str]:
    """The flags ``compiler`` builds with: CFLAGS, and NATIVE where :func:`native_target` resolves it."""
    return [*CFLAGS, NATIVE] if native_target(tuple(compiler)) else list(CFLAGS)


def enabled() -> bool:
    return os.environ.get(COMPILE_ENV, "1") != "0"


def settings() -> tuple:
    """What decides how :func:`compile_function` compiles: on or off, the cache folder, ``$CC``.
    Keep a compiled function in process only as long as these stay the same."""
    return enabled(), os.environ.get(CACHE_ENV, ""), os.environ.get("CC", "")


def function_key(fn: ca.Function, compiler: list[str]) -> str:
    """Hex key of ``fn`` compiled by ``compiler`` on this platform with these versions, flags and CPU target."""
    return source_key(fn.serialize(), compiler)


def source_key(payload: str, compiler: list[str]) -> str:
    """Hex key of code ``payload`` (a serialized function or C source) compiled by ``compiler`` on
    this platform with these versions, flags and CPU target."""
    h = hashlib.sha256()
    parts = (payload, ca.__version__, version("aeromanip"), sys.platform, platform.machine(),
             shlex.join(compiler), compiler_version(tuple(compiler)), " ".join(compile_flags(compiler)),
             native_target(tuple(compiler)) or "")
    for part in parts:
        h.update(part.encode() + b"\0")
    return h.hexdigest()[:24]


def elf_exports(data: bytes, symbol: str) -> bool:
    """Whether ``data`` is an ELF shared library whose dynamic symbol table defines ``symbol``.

    Reads the section headers and ``.dynsym`` directly, so a damaged file is rejected, not loaded.
    """
    if data[:4] != b"\x7fELF" or data[4] not in (1, 2) or data[5] not in (1, 2):
        return False
    is64, end = data[4] == 2, "<" if data[5] == 1 else ">"
    try:
        if is64:
            shoff, = struct.unpack_from(end + "Q", data, 0x28)
            shentsize, shnum = struct.unpack_from(end + "HH", data, 0x3A)
            shdr, sym = end + "IIQQQQIIQQ", end + "IBBHQQ"
        else:
            shoff, = struct.unpack_from(end + "I", data, 0x20)
            shentsize, shnum = struct.unpack_from(end + "HH", data, 0x2E)
            shdr, sym = end + "IIIIIIIIII", end + "IIIBBH"
        sections = [struct.unpack_from(shdr, data, shoff + i * shentsize) for i in range(shnum)]
        want = symbol.encode() + b"\0"
        for sh in sections:
            if sh[1] != 11:  # SHT_DYNSYM
                continue
            offset, size, link, entsize = sh[4], sh[5], sh[6], sh[9]
            if entsize == 0 or offset + size > len(data):
                return False
            stroff = sections[link][4]
            for k in range(size // entsize):
                fields = struct.unpack_from(sym, data, offset + k * entsize)
                name, shndx = fields[0], fields[3] if is64 else fields[5]
                if shndx != 0 and data[stroff + name : stroff + name + len(want)] == want:
                    return True
    except (struct.error, IndexError, OverflowError):
        return False
    return False


@functools.cache
def _fallback_folder() -> Path:
    """A private temporary cache folder for this process, removed at exit."""
    folder = Path(tempfile.mkdtemp(prefix="aeromanip-cache-"))
    atexit.register(shutil.rmtree, folder, True)
    return folder


def _usable_folder(folder: Path) -> Path:
    """``folder`` if entries can be created in it (its stale temporary folders are then removed,
    once per process), else a temporary fallback, with a warning."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        os.rmdir(tempfile.mkdtemp(prefix=TMP_PREFIX, dir=folder))
    except OSError as e:
        try:
            fallback = _fallback_folder()
        except OSError as e2:
            raise _Unusable(f"neither the compile cache folder {folder} nor a temporary folder is usable ({e2})") from None
        _warn_once("folder", f"compile cache folder {folder} is unusable ({e.strerror or e}): caching in {fallback} for this run", 3)
        return fallback
    if folder not in _cleaned:
        _cleaned.add(folder)
        now = time.time()
        for p in folder.glob(TMP_PREFIX + "*"):
            try:
                stale = now - p.stat().st_mtime > STALE_S
            except OSError:
                continue  # removed meanwhile by a concurrent run
            if stale:
                shutil.rmtree(p, ignore_errors=True)
    return folder


def _problem(lib: Path, symbol: str) -> str | None:
    """Why the cached library ``lib`` must not be loaded, or None if it matches its checksum
    file and exports ``symbol``."""
    sha = lib.with_name(lib.name + ".sha256")
    try:
        data = lib.read_bytes()
        expected = sha.read_bytes().strip()
    except FileNotFoundError as e:
        return f"{e.filename} is missing"
    except OSError as e:
        return f"{lib} cannot be read ({e.strerror or e})"
    if hashlib.sha256(data).hexdigest().encode() != expected:
        return f"{lib} does not match its checksum {sha.name}"
    if sys.platform != "darwin" and not elf_exports(data, symbol):  # macOS libraries are Mach-O
        return f"{lib} does not export {symbol}"
    return None


def _discard(entry: Path) -> None:
    """Remove a cache entry, renaming it away first so that no run sees it half-deleted."""
    trash = entry.with_name(f"{TMP_PREFIX}{uuid.uuid4().hex}")
    try:
        os.rename(entry, trash)
    except OSError:
        return  # already removed by a concurrent run
    shutil.rmtree(trash, ignore_errors=True)


def _write_casadi(fn: ca.Function, name: str, folder: Path) -> None:
    """Write CasADi's C code of ``fn``, exported as ``name``, to ``folder/name.c``."""
    args = fn.mx_in()
    wrapped = ca.Function(name, args, fn.call(args), fn.name_in(), fn.name_out())
    gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    gen.add(wrapped)
    gen.generate(str(folder) + os.sep)


def _build(write, name: str, symbol: str, compiler: list[str], folder: Path) -> None:
    """Compile the C file ``write(tmp)`` writes as ``tmp/name.c`` into ``name.so`` exporting
    ``symbol`` and commit it as the entry ``folder/name`` (unless a concurrent run committed a good
    one first). Raises _Unusable if the compiler fails."""
    tmp = Path(tempfile.mkdtemp(prefix=TMP_PREFIX, dir=folder))
    try:
        write(tmp)
        lib = tmp / f"{name}.so"
        cmd = [*compiler, *compile_flags(compiler), "-o", lib.name, f"{name}.c", "-lm"]
        # relative names: the library's bytes do not depend on the build folder's name
        try:
            proc = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True)
        except OSError as e:
            raise _Unusable(f"the C compiler {shlex.join(compiler)} does not run ({e})") from None
        if proc.returncode != 0:
            lines = proc.stderr.strip().splitlines() or ["no message"]
            first = next((ln for ln in lines if "error" in ln), lines[-1])
            raise _Unusable(f"compiling {name}.c with {shlex.join(compiler)} failed (exit code {proc.returncode}: {first})")
        data = lib.read_bytes() if lib.is_file() else b""
        if sys.platform != "darwin" and not elf_exports(data, symbol):
            raise _Unusable(f"{shlex.join(compiler)} made no shared library exporting {symbol}")
        (tmp / f"{name}.so.sha256").write_text(hashlib.sha256(data).hexdigest() + "\n")
        (tmp / f"{name}.c").unlink()
        entry = folder / name
        try:
            os.rename(tmp, entry)  # atomic; fails if a concurrent run committed the entry first
        except OSError:
            if _problem(entry / lib.name, symbol) is not None:
                raise _Unusable(f"the cache entry {entry} is damaged and cannot be replaced") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _entry(prefix: str, payload: str, symbol, write) -> Path:
    """The verified cached library of code ``payload`` (built by ``write(tmp, name)`` as
    ``tmp/name.c`` on a miss), named ``prefix_<key>``, exporting ``symbol`` (a name, or a function
    of the entry's name). Raises _Unusable when no compiler or cache folder works."""
    compiler = c_compiler()
    if compiler is None:
        cc = os.environ.get("CC")
        raise _Unusable(f"no C compiler found ({f'$CC = {cc!r}' if cc else 'cc, gcc, clang or $CC'})")
    name = f"{prefix}_{source_key(payload, compiler)}"
    symbol = symbol(name) if callable(symbol) else symbol
    folder = _usable_folder(cache_dir())
    entry = folder / name
    lib = entry / f"{name}.so"
    build = not entry.exists()
    if not build and (problem := _problem(lib, symbol)):
        warnings.warn(f"compile cache: {problem}; rebuilding it", stacklevel=3)
        _discard(entry)
        build = True
    if build:
        _build(lambda tmp: write(tmp, name), name, symbol, compiler, folder)
    return lib


def compile_function(fn: ca.Function) -> ca.Function:
    """Return the compiled (cached) version of ``fn``; ``fn`` itself when compilation is off, or,
    with a warning, when no compiler or cache folder works."""
    if not enabled():
        return fn
    try:
        lib = _entry(fn.name(), fn.serialize(), lambda name: name, lambda tmp, name: _write_casadi(fn, name, tmp))
        name = lib.parent.name
        try:
            return ca.external(name, str(lib))
        except RuntimeError as e:
            _discard(lib.parent)
            raise _Unusable(f"{lib} does not load ({str(e).strip().splitlines()[-1]})") from None
    except _Unusable as e:
        _warn_once("vm", f"{e}: using CasADi's virtual machine, which is slower", 2)
        return fn


def compile_source(prefix: str, source: str, symbol: str) -> Path | None:
    """The cached shared library (path, checksum and ``symbol`` verified) of the C ``source``,
    compiled as :func:`compile_function` compiles; None when compilation is off or, with a
    warning, when no compiler or cache folder works (the caller then uses another path)."""
    if not enabled():
        return None
    try:
        return _entry(prefix, source, symbol, lambda tmp, name: (tmp / f"{name}.c").write_text(source))
    except _Unusable as e:
        _warn_once("source", f"{e}: {prefix} is not compiled", 2)
        return None


@dataclass(frozen=True, eq=False)
class BufferedCall:
    """A one-input, one-output function called through CasADi's buffer interface, without
    allocating: write ``inp``, call ``call()``, read ``out`` (overwritten by the next call)."""

    inp: np.ndarray
    out: np.ndarray
    call: object
    _buffer: object = field(repr=False)  # keeps CasADi's buffer, which points into inp and out, alive

    @classmethod
    def of(cls, fn: ca.Function, inp: np.ndarray | None = None, out: np.ndarray | None = None) -> "BufferedCall":
        """``fn`` called on ``inp`` to ``out`` (float64 arrays of its sizes; new zeros when not given)."""
        buf, trigger = fn.buffer()
        inp = np.zeros(fn.nnz_in()) if inp is None else inp
        out = np.zeros(fn.nnz_out()) if out is None else out
        buf.set_arg(0, memoryview(inp))
        buf.set_res(0, memoryview(out))
        return cls(inp, out, trigger, buf)
