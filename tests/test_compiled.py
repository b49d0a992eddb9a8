"""Generated C: same numbers as CasADi's VM, cached on disk by content, VM fallback without cc."""

from dataclasses import replace
import numpy as np
import pytest

from aeromanip import compiled
from aeromanip.experiment import load_scenario, shipped_scenario, simulate


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(compiled.CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_compiled_loop_matches_the_vm_and_is_cached(cache, monkeypatch):
    sc = load_scenario(shipped_scenario("reach"))
    monkeypatch.setenv(compiled.COMPILE_ENV, "0")
    vm = simulate(sc)
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    cold = simulate(sc)
    libs = sorted(cache.glob("*/*.so"))  # the loop and the reference's jets at the chunk's times
    assert [p.name.split("_")[0] for p in libs] == ["closed", "jet"]
    mtimes = [p.stat().st_mtime_ns for p in libs]
    warm = simulate(sc)
    assert sorted(cache.glob("*/*.so")) == libs and [p.stat().st_mtime_ns for p in libs] == mtimes
    for col in vm.columns:
        np.testing.assert_allclose(cold.data[col], vm.data[col], rtol=0, atol=1e-12 * (1 + np.abs(vm.data[col]).max()))
        np.testing.assert_array_equal(warm.data[col], cold.data[col])
    # anything baked into the loop changes the key: a different step compiles the loop anew (not the
    # jets, which are functions of time alone)
    simulate(replace(sc, dt=0.002))
    assert len(list(cache.glob("*/*.so"))) == 3


def test_without_a_compiler_the_vm_runs_with_a_warning(cache, monkeypatch):
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    monkeypatch.setattr(compiled, "c_compiler", lambda: None)
    monkeypatch.setattr(compiled, "_warned", set())
    import casadi as ca

    x = ca.SX.sym("x")
    f = ca.Function("sq", [x], [x * x])
    with pytest.warns(UserWarning, match="no C compiler found"):
        g = compiled.compile_function(f)
    assert g is f and not cache.exists()


def test_other_waypoints_at_the_same_times_reuse_the_compiled_loop(cache, monkeypatch, tmp_path):
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    text = shipped_scenario("reach").read_text()
    other = tmp_path / "other.toml"
    other.write_text(text.replace("[2.0, 0.0, 0.5]]", "[1.5, 0.4, 0.3]]").replace("[2.49, 0.0, 0.35]]", "[1.9, 0.6, 0.2]]"))
    a = simulate(load_scenario(shipped_scenario("reach")))
    b = simulate(load_scenario(other))
    assert len(list(cache.glob("*/*.so"))) == 2
    assert b.data["com_ref_x"][-1] == pytest.approx(1.5) and b.data["tip_ref_y"][-1] == pytest.approx(0.6)
    assert a.data["com_ref_x"][-1] == pytest.approx(2.0)
    assert b.summary["final_tip_error_m"] < 1e-3


def test_the_key_follows_the_flags_and_the_cpu_target(monkeypatch):
    import casadi as ca

    x = ca.SX.sym("x")
    f, cc = ca.Function("sq", [x], [x * x]), compiled.c_compiler()
    key = compiled.function_key(f, cc)
    monkeypatch.setattr(compiled, "CFLAGS", [*compiled.CFLAGS, "-g"])
    assert compiled.function_key(f, cc) != key
    monkeypatch.undo()
    monkeypatch.setattr(compiled, "native_target", lambda argv: "-march=some-other-cpu")
    assert compiled.function_key(f, cc) != key
    monkeypatch.setattr(compiled, "native_target", lambda argv: None)
    assert compiled.function_key(f, cc) != key and compiled.NATIVE not in compiled.compile_flags(cc)


def test_the_native_build_computes_what_the_portable_one_does_bit_for_bit(cache, monkeypatch):
    """-march=native allows FMA instructions (gcc forms them from -O2 on); without contraction the
    results stay the same."""
    if compiled.native_target(tuple(compiled.c_compiler())) is None:
        pytest.skip("the compiler does not take -march=native")
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    sc = replace(load_scenario(shipped_scenario("reach")), duration=1.0)
    native = simulate(sc)
    monkeypatch.setattr(compiled, "native_target", lambda argv: None)
    from aeromanip.experiment import build

    build(sc).loop._compiled.clear()  # the loop keeps its compiled chunk: build it again, portable
    portable = simulate(sc)
    assert len(list(cache.glob("*/*.so"))) == 4
    for col in native.columns:
        np.testing.assert_array_equal(native.data[col], portable.data[col])
