"""Runs in SIMD lanes: a CasADi SX step generated as C for a batch of runs, structure of arrays.

:func:`kernel_source` walks a step's instruction list (``Function.n_instructions``,
``instruction_id``, ``instruction_input``, ``instruction_output``, ``instruction_constant``)
and writes one C statement per instruction on a *lane* type ``V``: each operation of the step then
acts on ``lanes`` runs at once. The body is target-neutral: it uses only ``V``, arithmetic, and
the macros of a target prelude (:func:`prelude`): comparisons and logic give 1.0 or 0.0 per lane
(``VLT``, ``VAND``, ...), ``if_else`` is a lane-wise select (``VIFZ``), and the transcendental
functions are called lane by lane (``VMAP1``, ``VMAP2``). The CPU prelude makes ``V`` a GCC/Clang
vector of ``lanes`` doubles (``vector_size(8 lanes)``: 4 with AVX2, 8 with AVX-512); with
``lanes = 1`` it is a plain double, which is the same kernel one run per thread (the form a GPU
target would take, with its own driver).

Every operation is the one CasADi's own generated C performs (the same libm calls, ``c ? x : 0``,
``fmin``, ``2.*x``, ...), compiled with the same flags (no contraction into fused multiply-adds),
so a run in a lane gives the scalar loop's numbers bit for bit (tested).

:class:`LaneKernel` drives the generated step over a chunk of steps for a batch of runs: it
transposes each group of ``lanes`` runs into lanes (a last, partial group repeats its last run),
steps them while the chunk's times are >= 0 (negative times pad a run's last chunk) and writes the
states back; the groups are shared out over threads (the call releases the GIL).
"""

from __future__ import annotations

import ctypes
import functools
import os
import threading
from pathlib import Path

import casadi as ca
import numpy as np

import aeromanip.compiled as compiled
from aeromanip.sxpass import call_target

SIMD_ENV = "AEROMANIP_SIMD"  # "0": no lanes; "1", "4" or "8": that many lanes (default: the CPU's widest)
SYMBOL = "lanes_run"

_BINARY = {ca.OP_ADD: "({0}+{1})", ca.OP_SUB: "({0}-{1})", ca.OP_MUL: "({0}*{1})", ca.OP_DIV: "({0}/{1})",
           ca.OP_LT: "VLT({0},{1})", ca.OP_LE: "VLE({0},{1})", ca.OP_EQ: "VEQ({0},{1})", ca.OP_NE: "VNE({0},{1})",
           ca.OP_AND: "VAND({0},{1})", ca.OP_OR: "VOR({0},{1})", ca.OP_IF_ELSE_ZERO: "VIFZ({0},{1})",
           ca.OP_FMIN: "VMAP2(lane_fmin,{0},{1})", ca.OP_FMAX: "VMAP2(lane_fmax,{0},{1})", ca.OP_ATAN2: "VMAP2(atan2,{0},{1})",
           ca.OP_POW: "VMAP2(pow,{0},{1})", ca.OP_CONSTPOW: "VMAP2(pow,{0},{1})", ca.OP_FMOD: "VMAP2(fmod,{0},{1})",
           ca.OP_COPYSIGN: "VMAP2(copysign,{0},{1})", ca.OP_HYPOT: "VMAP2(lane_hypot,{0},{1})"}
_UNARY = {ca.OP_ASSIGN: "{0}", ca.OP_NEG: "(-{0})", ca.OP_SQ: "({0}*{0})", ca.OP_TWICE: "(2.*{0})",
          ca.OP_INV: "(1./{0})", ca.OP_NOT: "VNOT({0})", ca.OP_SQRT: "VSQRT({0})", ca.OP_FABS: "VFABS({0})",
          ca.OP_SIGN: "VMAP1(lane_sign,{0})",
          **{op: f"VMAP1({fn},{{0}})" for op, fn in (
              (ca.OP_EXP, "exp"), (ca.OP_LOG, "log"), (ca.OP_SIN, "sin"), (ca.OP_COS, "cos"), (ca.OP_TAN, "tan"),
              (ca.OP_ASIN, "asin"), (ca.OP_ACOS, "acos"), (ca.OP_ATAN, "atan"), (ca.OP_FLOOR, "floor"),
              (ca.OP_CEIL, "ceil"), (ca.OP_ERF, "erf"), (ca.OP_SINH, "sinh"), (ca.OP_COSH, "cosh"),
              (ca.OP_TANH, "tanh"), (ca.OP_ASINH, "asinh"), (ca.OP_ACOSH, "acosh"), (ca.OP_ATANH, "atanh"),
              (ca.OP_LOG1P, "log1p"), (ca.OP_EXPM1, "expm1"))}}


class Unsupported(Exception):
    """The step holds something the generator does not translate (the message says what); the
    caller keeps the scalar loop."""


def lanes_available() -> int:
    """Lanes of doubles this machine's vector unit takes: ``$AEROMANIP_SIMD`` if set (0: none),
    else 8 with AVX-512F, 4 with AVX2 (x86-64, Linux's /proc/cpuinfo), 0 otherwise or where the
    compiler does not target the CPU (``-march=native``)."""
    env = os.environ.get(SIMD_ENV)
    if env is not None:
        return int(env) if env in ("0", "1", "4", "8") else 0
    return _cpu_lanes()


@functools.cache
def _cpu_lanes() -> int:
    try:
        flags = next(ln.split(":", 1)[1].split() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                     if ln.startswith("flags"))
    except (OSError, StopIteration):
        return 0
    cc = compiled.c_compiler()
    if cc is None or not compiled.native_target(tuple(cc)):
        return 0
    return 8 if "avx512f" in flags else 4 if "avx2" in flags else 0


def prelude(lanes: int) -> str:
    """The target's definitions of the lane type ``V`` and the macros the kernel body uses: a
    GCC/Clang vector of ``lanes`` doubles, or a plain double for ``lanes = 1``."""
    # CasADi's helpers, not inlined: gcc takes fmin and fmax for commutative and may swap their
    # arguments at a call it sees, which changes the sign of a zero result (fmin(0., -0.))
    head = "#define _GNU_SOURCE\n#include <math.h>\n#include <string.h>\n" + "".join(
        f"static __attribute__((noinline)) double lane_{name}({args}) {{ return {body}; }}\n" for name, args, body in (
            ("sign", "double x", "x<0 ? -1 : x>0 ? 1 : x"), ("fmin", "double x, double y", "fmin(x, y)"),
            ("fmax", "double x, double y", "fmax(x, y)"), ("hypot", "double x, double y", "hypot(x, y)")))
    if lanes == 1:
        return head + r"""typedef double V;
#define LANES 1
#define VLANE(v, l) (v)
#define VLT(a,b) ((double)((a)<(b)))
#define VLE(a,b) ((double)((a)<=(b)))
#define VEQ(a,b) ((double)((a)==(b)))
#define VNE(a,b) ((double)((a)!=(b)))
#define VAND(a,b) ((double)((a)&&(b)))
#define VOR(a,b) ((double)((a)||(b)))
#define VNOT(a) ((double)(!(a)))
#define VIFZ(c,x) ((c)?(x):0)
#define VSQRT(a) sqrt(a)
#define VFABS(a) fabs(a)
#define VMAP1(f,a) f(a)
#define VMAP2(f,a,b) f(a,b)
#define VSINCOS(a,s,c) sincos(a, &(s), &(c))
#define VSET(c) (c)
"""
    return head + f"""typedef double V __attribute__((vector_size({8 * lanes})));
typedef long long VI __attribute__((vector_size({8 * lanes})));
#define LANES {lanes}
""" + r"""#define VLANE(v, l) ((v)[l])
/* a comparison's lanes are all ones or zeros: masked with the bits of 1.0 it is 1.0 or 0.0 */
static inline V vmask(VI m) { return (V)(m & 0x3FF0000000000000LL); }
#define VLT(a,b) vmask((a)<(b))
#define VLE(a,b) vmask((a)<=(b))
#define VEQ(a,b) vmask((a)==(b))
#define VNE(a,b) vmask((a)!=(b))
#define VAND(a,b) vmask(((a)!=0) & ((b)!=0))
#define VOR(a,b) vmask(((a)!=0) | ((b)!=0))
#define VNOT(a) vmask((a)==0)
/* c ? x : 0 per lane (a NaN c selects x, as in C) */
#define VIFZ(c,x) ((V)(((c)!=0) & (VI)(x)))
#define VFABS(a) ((V)((VI)(a) & 0x7FFFFFFFFFFFFFFFLL))
#define VSET(c) ((V){0} + (c))
#define VMAP1(f,a) ({ V a_ = (a), r_; for (int l_ = 0; l_ < LANES; ++l_) r_[l_] = f(a_[l_]); r_; })
#define VMAP2(f,a,b) ({ V a_ = (a), b_ = (b), r_; for (int l_ = 0; l_ < LANES; ++l_) r_[l_] = f(a_[l_], b_[l_]); r_; })
#define VSINCOS(a,s,c) do { V a_ = (a); for (int l_ = 0; l_ < LANES; ++l_) { double s_, c_; sincos(a_[l_], &s_, &c_); \
  (s)[l_] = s_; (c)[l_] = c_; } } while (0)
/* sqrt is IEEE, correctly rounded: the vector instruction gives libm's bits (gcc's own builtins:
   <immintrin.h> would take longer to parse than the kernel to compile) */
#if defined(__AVX512F__) && LANES == 8 && defined(__GNUC__) && !defined(__clang__)
#define VSQRT(a) __builtin_ia32_sqrtpd512_mask((a), (a), (unsigned char)-1, 4)
#elif defined(__AVX__) && LANES == 4 && defined(__GNUC__) && !defined(__clang__)
#define VSQRT(a) __builtin_ia32_sqrtpd256(a)
#else
#define VSQRT(a) VMAP1(sqrt,a)
#endif
"""


def _functions(fn: ca.Function) -> list[ca.Function]:
    """``fn`` and the SX functions it calls, callees first; Unsupported for other callees."""
    if not fn.is_a("SXFunction"):
        raise Unsupported(f"{fn.name()} is a {fn.class_name()}, not an SX function")
    out = []
    for g in fn.find_functions(0):
        out += [h for h in _functions(g) if h.name() not in {o.name() for o in out}]
    return out + [fn]


def _body(fn: ca.Function) -> str:
    """C of ``fn`` on lanes: ``static void <name>(const V* in, V* out)``, ``in`` and ``out`` its
    inputs' and outputs' nonzeros one after the other."""
    offs_in = np.r_[0, np.cumsum([fn.nnz_in(i) for i in range(fn.n_in())])].astype(int)
    offs_out = np.r_[0, np.cumsum([fn.nnz_out(i) for i in range(fn.n_out())])].astype(int)
    lines, pairs = [], _sincos_pairs(fn)
    for k in range(fn.n_instructions()):
        op, i, o = fn.instruction_id(k), fn.instruction_input(k), fn.instruction_output(k)
        if k in pairs:  # sin and cos of one value: one sincos per lane (glibc's gives sin's and cos's bits)
            first, second = pairs[k]
            if k == first:
                lines.append(f"VSINCOS(w{i[0]}, {'w%d' % o[0] if op == ca.OP_SIN else f'p{k}'}, "
                             f"{'w%d' % o[0] if op == ca.OP_COS else f'p{k}'});")
            else:
                lines.append(f"w{o[0]}=p{first};")
        elif op == ca.OP_CONST:
            lines.append(f"w{o[0]}=VSET({_literal(fn.instruction_constant(k))});")
        elif op == ca.OP_INPUT:
            lines.append(f"w{o[0]}=in[{offs_in[i[0]] + i[1]}];")
        elif op == ca.OP_OUTPUT:
            lines.append(f"out[{offs_out[o[0]] + o[1]}]=w{i[0]};")
        elif op == ca.OP_CALL:
            try:
                g = call_target(fn, k, fn.find_functions(0))
            except ValueError as e:
                raise Unsupported(str(e)) from None
            args = ", ".join(f"w{a}" if a >= 0 else "VSET(0.)" for a in i)
            lines.append(f"{{ V ci[{max(1, len(i))}] = {{{args}}}, co[{max(1, len(o))}]; {_cname(g)}(ci, co);")
            lines += [f"  w{r}=co[{j}];" for j, r in enumerate(o) if r >= 0]
            lines.append("}")
        elif op in _BINARY:
            lines.append(f"w{o[0]}={_BINARY[op].format(f'w{i[0]}', f'w{i[1]}')};")
        elif op in _UNARY:
            lines.append(f"w{o[0]}={_UNARY[op].format(f'w{i[0]}')};")
        else:
            raise Unsupported(f"{fn.name()}: instruction {k} is CasADi operation {op}, which has no lane form here")
    names = [f"w{j}" for j in range(fn.sz_w())] + sorted({f"p{a}" for a, _ in pairs.values()})
    decl = f"  V {', '.join(names)};\n" if names else ""
    return (f"static __attribute__((noinline)) void {_cname(fn)}(const V* restrict in, V* restrict out) {{\n{decl}"
            + "".join(f"  {ln}\n" for ln in lines) + "}\n")


def _sincos_pairs(fn: ca.Function) -> dict:
    """{instruction: (first, second)} for the sine and the cosine of one value in ``fn``, each
    pair by the instructions computing them (the first defines the other's result ``p<first>``)."""
    slot, seen, pairs = {}, {}, {}
    for k in range(fn.n_instructions()):
        op, i, o = fn.instruction_id(k), fn.instruction_input(k), fn.instruction_output(k)
        if op in (ca.OP_SIN, ca.OP_COS):
            key = (slot[i[0]], op == ca.OP_SIN)
            partner = seen.get((key[0], not key[1]))
            if partner is not None and partner not in pairs:
                pairs[partner] = pairs[k] = (partner, k)
            seen.setdefault(key, k)
        if op == ca.OP_CALL:
            slot.update({r: (k, j) for j, r in enumerate(o) if r >= 0})
        elif op != ca.OP_OUTPUT:
            slot[o[0]] = (k, 0)
    return pairs


def _literal(c: float) -> str:
    """C literal of the double ``c``, exactly (17 significant digits), inf and NaN included."""
    c = float(c)
    return repr(c) if np.isfinite(c) else "NAN" if np.isnan(c) else "INFINITY" if c > 0 else "(-INFINITY)"


def _cname(fn: ca.Function) -> str:
    return "f_" + "".join(c if c.isalnum() else "_" for c in fn.name())


def kernel_source(step: ca.Function, lanes: int, per_step: list[int]) -> str:
    """C source of the lanes kernel of ``step`` (SX; inputs the state, the time, then per-step
    inputs of sizes ``per_step``; first output the next state), with the driver
    ``lanes_run`` (see :class:`LaneKernel`). Unsupported if an instruction has no lane form."""
    nx = step.nnz_in(0)
    if step.nnz_out(0) != nx or step.nnz_in(1) != 1 or [step.nnz_in(i) for i in range(2, step.n_in())] != per_step:
        raise Unsupported(f"{step.name()}: expected (X, t, per-step inputs {per_step}) -> (X_next, ...)")
    bodies = "\n".join(_body(g) for g in _functions(step))
    nin, nout = step.nnz_in(), step.nnz_out()
    offs = np.r_[nx + 1, nx + 1 + np.cumsum(per_step)].astype(int)
    feeds = "".join(
        f"      for (long q = 0; q < {w}; ++q) {{\n"
        f"        if (shared[{j}]) in[{offs[j]} + q] = VSET(seq[{j}][k * {w} + q]);\n"
        f"        else for (int l = 0; l < LANES; ++l) VLANE(in[{offs[j]} + q], l) = seq[{j}][(run[l] * steps + k) * {w} + q];\n"
        f"      }}\n" for j, w in enumerate(per_step))
    driver = f"""
/* Step runs [0, runs) of states X (runs x {nx}, a run's state contiguous, updated in place) over the
   steps k of a chunk while ts[k] >= 0; per-step input j is seq[j], (steps x width) when shared[j]
   (the same for every run), else (runs x steps x width). */
__attribute__((visibility("default"))) void {SYMBOL}(long runs, long steps, double* X, const double* ts,
                                                const double* const* seq, const int* shared) {{
  V in[{max(1, nin)}], out[{max(1, nout)}];
  for (long b = 0; b < runs; b += LANES) {{
    long run[LANES];
    for (int l = 0; l < LANES; ++l) run[l] = b + l < runs ? b + l : runs - 1;
    for (long i = 0; i < {nx}; ++i) for (int l = 0; l < LANES; ++l) VLANE(in[i], l) = X[run[l] * {nx} + i];
    for (long k = 0; k < steps && ts[k] >= 0; ++k) {{
      in[{nx}] = VSET(ts[k]);
{feeds}      {_cname(step)}(in, out);
      memcpy(in, out, sizeof(V) * {nx});
    }}
    for (long i = 0; i < {nx}; ++i) for (int l = 0; l < LANES && b + l < runs; ++l) X[(b + l) * {nx} + i] = VLANE(in[i], l);
  }}
}}
"""
    return prelude(lanes) + "\n" + bodies + driver


class LaneKernel:
    """The compiled lanes kernel of a step (see :func:`kernel_source`), or None from :meth:`of`
    when there is no vector unit, no compiler, or the step has no lane form."""

    def __init__(self, lib: Path, lanes: int, nx: int, per_step: list[int]):
        self.lanes, self.nx, self.per_step = lanes, nx, per_step
        self._fn = getattr(ctypes.CDLL(str(lib)), SYMBOL)
        self._fn.restype = None
        self._fn.argtypes = [ctypes.c_long, ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]

    @classmethod
    def of(cls, step: ca.Function, per_step: list[int], lanes: int | None = None) -> "LaneKernel | None":
        lanes = lanes_available() if lanes is None else lanes
        if lanes < 1:
            return None
        try:
            source = kernel_source(step, lanes, per_step)
        except Unsupported:
            return None
        lib = compiled.compile_source(f"lanes{lanes}_{step.name()}", source, SYMBOL)
        return None if lib is None else cls(lib, lanes, step.nnz_in(0), per_step)

    def __call__(self, X: np.ndarray, ts: np.ndarray, seq: list[np.ndarray], shared: list[bool], threads: int | None = None) -> None:
        """Step the runs of ``X`` (runs x nx, C order, float64, updated in place) over the chunk of
        times ``ts`` with per-step inputs ``seq`` ((steps x width) when ``shared``, else (runs *
        steps x width), C order), the groups of lanes shared out over ``threads`` (default all cores)."""
        runs, steps = X.shape[0], len(ts)
        assert X.flags.c_contiguous and X.dtype == np.float64 and X.shape[1] == self.nx
        seq = [np.ascontiguousarray(s, dtype=float) for s in seq]
        flags = (ctypes.c_int * max(1, len(seq)))(*map(int, shared))
        groups = -(-runs // self.lanes)
        parts = max(1, min(threads or os.cpu_count() or 1, groups))
        bounds = [self.lanes * (groups * p // parts) for p in range(parts)] + [runs]

        def call(a, b):
            ptrs = (ctypes.c_void_p * max(1, len(seq)))(
                *[s.ctypes.data + (0 if sh else a * steps * s.shape[-1] * 8) for s, sh in zip(seq, shared)])
            self._fn(b - a, steps, X.ctypes.data + a * self.nx * 8, ts.ctypes.data, ptrs, flags)

        workers = [threading.Thread(target=call, args=(bounds[p], bounds[p + 1])) for p in range(1, parts)]
        for w in workers:
            w.start()
        call(bounds[0], bounds[1])
        for w in workers:
            w.join()
