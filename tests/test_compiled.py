"""Generated C: same numbers as CasADi's VM, cached on disk by content, VM fallback without cc."""

import numpy as np
import pytest

from aeromanip import compiled
from aeromanip.scenario import load_scenario, shipped_scenario, simulate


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
    libs = sorted(cache.glob("*.so"))
    assert len(libs) == 1
    mtime = libs[0].stat().st_mtime_ns
    warm = simulate(sc)
    assert sorted(cache.glob("*.so")) == libs and libs[0].stat().st_mtime_ns == mtime
    for col in vm.columns:
        np.testing.assert_allclose(cold.data[col], vm.data[col], rtol=0, atol=1e-12 * (1 + np.abs(vm.data[col]).max()))
        np.testing.assert_array_equal(warm.data[col], cold.data[col])
    # anything baked into the loop changes the key: a different step compiles anew
    sc.dt = 0.002
    simulate(sc)
    assert len(list(cache.glob("*.so"))) == 2


def test_without_a_compiler_the_vm_runs_with_a_warning(cache, monkeypatch):
    monkeypatch.setenv(compiled.COMPILE_ENV, "1")
    monkeypatch.setattr(compiled, "c_compiler", lambda: None)
    monkeypatch.setattr(compiled, "_warned", False)
    import casadi as ca

    x = ca.SX.sym("x")
    f = ca.Function("sq", [x], [x * x])
    with pytest.warns(UserWarning, match="no C compiler found"):
        g = compiled.compile_function(f)
    assert g is f and not cache.exists()
