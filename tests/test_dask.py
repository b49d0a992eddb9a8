"""Sweeps on a Dask cluster of two worker processes on the loopback address: the same SweepResult
as in this process, bit for bit, whatever the batches; a worker killed mid-sweep loses no run."""

import os
import signal
from dataclasses import fields, replace

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from aeromanip.experiment import load_scenario, shipped_scenario  # noqa: E402
from aeromanip.errors import ArgumentError  # noqa: E402
from aeromanip.sweep import sweep  # noqa: E402

SCENARIO = replace(load_scenario(shipped_scenario("reach")), duration=0.3)


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as c:
        yield c


def offsets(runs: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    rpy = rng.normal(scale=0.3, size=(runs, 3))
    rpy[1] = (3.14, 0.0, 0.0)  # an attitude error at pi: the rotation_error check stops this run at once
    return {"com_offsets": rng.normal(scale=0.05, size=(runs, 3)), "rpy_offsets": rpy,
            "omega_offsets": rng.normal(scale=0.5, size=(runs, 3))}


def assert_same(a, b):
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "wall_time_s":
            continue
        if isinstance(x, list) or x is None:
            assert x == y, f.name
        else:
            np.testing.assert_array_equal(x, y, err_msg=f.name)  # exact; NaN where NaN


def test_a_dask_sweep_equals_the_local_one_bit_for_bit(cluster):
    kw = offsets(40, seed=0)
    local = sweep(SCENARIO, **kw)
    assert local.stop_check[1] == "rotation_error" and (~local.stopped).sum() == 39
    seen = []
    with distributed.Client(cluster) as client:
        remote = sweep(SCENARIO, chunk=6, scheduler=client, progress=lambda done, total: seen.append((done, total)), **kw)
    assert_same(local, remote)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen) and seen[-1] == (40, 40) and len(seen) == 7
    assert_same(local, sweep(SCENARIO, chunk=32, scheduler=cluster.scheduler_address, **kw))  # by address


def test_a_worker_killed_mid_sweep_loses_no_run(cluster):
    kw = offsets(36, seed=1)
    local = sweep(SCENARIO, **kw)
    with distributed.Client(cluster) as client:
        client.wait_for_workers(2, timeout=60)
        before = client.run(os.getpid)
        killed = []

        def kill_a_worker(done, total):
            if not killed:  # the other worker is busy with its batch, more are waiting
                killed.append(done)
                os.kill(next(iter(before.values())), signal.SIGKILL)

        remote = sweep(SCENARIO, chunk=3, scheduler=client, progress=kill_a_worker, **kw)
        assert killed and killed[0] < 36
        client.wait_for_workers(2, timeout=60)  # the nanny starts a new worker process
        assert set(client.run(os.getpid).values()) != set(before.values())
    assert_same(local, remote)


def test_schedulers_are_checked_by_name():
    kw = offsets(3, seed=2)
    assert_same(sweep(SCENARIO, **kw), sweep(SCENARIO, scheduler="threads", **kw))
    with pytest.raises(ArgumentError, match="^scheduler: expected None, 'threads', a scheduler address or a "
                                         "distributed.Client, got int"):
        sweep(SCENARIO, scheduler=8786)
    with pytest.raises(ArgumentError, match="^chunk: expected a positive whole number"):
        sweep(SCENARIO, chunk=0)
