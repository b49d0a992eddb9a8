"""Generated C for CasADi functions, compiled with the system C compiler and cached on disk.

A function is keyed by its serialized form (which holds everything baked into it: model,
controller, retraction, gains, references, dt, steps), the CasADi and aeromanip versions and the
compiler flags. The cache lives in the platform's cache folder, or in ``$AEROMANIP_CACHE_DIR``.
Without a C compiler (or with ``AEROMANIP_COMPILE=0``) CasADi's own virtual machine evaluates the
function instead; a warning says so once.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from aeromanip import __version__

CACHE_ENV = "AEROMANIP_CACHE_DIR"
COMPILE_ENV = "AEROMANIP_COMPILE"
CFLAGS = ["-O1", "-fPIC", "-shared"]  # -O1: as fast as -O2 here on these straight-line bodies, half the compile time
_warned = False


def cache_dir() -> Path:
    """Folder of compiled functions: ``$AEROMANIP_CACHE_DIR`` or the platform cache folder."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    from platformdirs import user_cache_dir

    return Path(user_cache_dir("aeromanip"))


def c_compiler() -> str | None:
    """The C compiler to use: ``$CC`` or the first of cc, gcc, clang on PATH."""
    for cand in ([os.environ["CC"]] if os.environ.get("CC") else []) + ["cc", "gcc", "clang"]:
        path = shutil.which(cand)
        if path:
            return path
    return None


def enabled() -> bool:
    return os.environ.get(COMPILE_ENV, "1") != "0"


def function_key(fn: ca.Function) -> str:
    h = hashlib.sha256()
    for part in (fn.serialize(), ca.__version__, __version__, " ".join(CFLAGS)):
        h.update(part.encode())
    return h.hexdigest()[:24]


def compile_function(fn: ca.Function) -> ca.Function:
    """Return the compiled (cached) version of ``fn``, or ``fn`` itself when compilation is off."""
    global _warned
    if not enabled():
        return fn
    cc = c_compiler()
    if cc is None:
        if not _warned:
            warnings.warn("no C compiler found (cc, gcc, clang or $CC): using CasADi's virtual machine, which is slower", stacklevel=2)
            _warned = True
        return fn
    key = function_key(fn)
    name = f"{fn.name()}_{key}"
    folder = cache_dir()
    lib = folder / f"{name}.so"
    if not lib.exists():
        folder.mkdir(parents=True, exist_ok=True)
        args = fn.mx_in()
        wrapped = ca.Function(name, args, fn.call(args), fn.name_in(), fn.name_out())
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            src = Path(tmp) / f"{name}.c"
            gen = ca.CodeGenerator(src.name, {"with_header": False})
            gen.add(wrapped)
            gen.generate(tmp + os.sep)
            out = Path(tmp) / lib.name
            proc = subprocess.run([cc, *CFLAGS, "-o", str(out), str(src), "-lm"], capture_output=True, text=True)
            if proc.returncode != 0:
                raise RuntimeError(f"compiling {src.name} with {cc} failed:\n{proc.stderr[-2000:]}")
            os.replace(out, lib)  # atomic: a concurrent run sees the whole library or none
    return ca.external(name, str(lib))


@dataclass(frozen=True, eq=False)
class BufferedCall:
    """A one-input, one-output function called through CasADi's buffer interface, without
    allocating: write ``inp``, call ``call()``, read ``out`` (overwritten by the next call)."""

    inp: np.ndarray
    out: np.ndarray
    call: object
    _buffer: object = field(repr=False)  # keeps CasADi's buffer, which points into inp and out, alive

    @classmethod
    def of(cls, fn: ca.Function) -> "BufferedCall":
        buf, trigger = fn.buffer()
        inp, out = np.zeros(fn.nnz_in()), np.zeros(fn.nnz_out())
        buf.set_arg(0, memoryview(inp))
        buf.set_res(0, memoryview(out))
        return cls(inp, out, trigger, buf)
