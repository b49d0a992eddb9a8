"""Speed of the Gymnasium vector environment (aeromanip.envs.TrackVectorEnv), compiled.

    .venv/bin/python benchmarks/envs.py [reach|touch ...]

For each shipped scenario: environment steps per second of 64 copies under zero residual
actions (``step`` as a user calls it: packing, the one compiled call of the mapped environment
function, the autoreset bookkeeping), the median of ROUNDS rounds of STEPS vector steps; beside
it, in the same rounds, the compiled closed loop itself (``ClosedLoop.run_batch`` of the 64
copies over the same steps, the held loop the environment steps), and the ratio of the two per
round (median). Then the CasADi instruction counts of the environment function, the loop step
in it and the observation. Not part of the test suite.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from aeromanip.envs import TrackVectorEnv

COPIES, STEPS, ROUNDS = 64, 200, 9


def bench(name: str) -> None:
    t0 = time.perf_counter()
    venv = TrackVectorEnv(COPIES, name)
    build = time.perf_counter() - t0
    task, loop = venv.task, venv.task.experiment.loop
    zeros = np.zeros((COPIES, task.na))
    venv.reset(seed=0)
    X0 = venv.loop_states
    venv.step(zeros)
    loop.run_batch(X0, STEPS * task.period)  # compiles the batch

    def env_round():
        venv.reset(seed=0)
        t = time.perf_counter()
        for _ in range(STEPS):
            venv.step(zeros)
        return time.perf_counter() - t

    def loop_round():
        t = time.perf_counter()
        loop.run_batch(X0, STEPS * task.period)
        return time.perf_counter() - t

    env_t, loop_t = [], []
    for _ in range(ROUNDS):
        env_t.append(env_round())
        loop_t.append(loop_round())
    env_t, loop_t = np.array(env_t), np.array(loop_t)
    rate = COPIES * STEPS / np.median(env_t)
    print(f"{name}: {COPIES} copies, build + compile {build:.1f} s")
    print(f"  vector env step, all copies        {np.median(env_t) / STEPS * 1e6:9.1f} us   {rate:10.0f} env steps/s")
    print(f"  closed loop run_batch, per step    {np.median(loop_t) / STEPS * 1e6:9.1f} us   "
          f"{COPIES * STEPS / np.median(loop_t):10.0f} steps/s (records kept)")
    print(f"  ratio env / loop (median of rounds) {np.median(env_t / loop_t):8.2f}x")
    print(f"  instructions: env function {task.fn.n_instructions()}, loop step {task.step_fn.n_instructions()}, "
          f"observation {task.observe_fn.n_instructions()}")


if __name__ == "__main__":
    for name in sys.argv[1:] or ["reach", "touch"]:
        bench(name)
