"""Environment control steps per second (one core, baseline controller inside) and where the time goes.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_env.py [--episodes 5] [--randomize]``

Times with ``time.perf_counter`` around the parts of a step (patched in for the run only):
controller (``sim.baseline``: Pinocchio terms + QP build + solve), MuJoCo substeps (``mj_step``), the
runner's per-tick metrics (contacts, CoP hull, fall check), and the env's own work (observation, reward,
foot loads, info); plus the cost of ``sim.result()`` (the kick metrics) if it were attached to every step.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

import nao_kick_env.runner as runner_mod  # noqa: E402
from nao_kick_env.config import EnvConfig  # noqa: E402
from nao_kick_env.env import NaoKickEnv  # noqa: E402


class Timer:
    def __init__(self) -> None:
        self.total: dict[str, float] = {}

    def wrap(self, name: str, fn):
        def inner(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                self.total[name] = self.total.get(name, 0.0) + time.perf_counter() - t0

        return inner


class _MujocoProxy:
    """The mujoco module as the runner sees it, with a timed ``mj_step``."""

    def __init__(self, step) -> None:
        self.mj_step = step

    def __getattr__(self, name: str):
        return getattr(mujoco, name)


def run(episodes: int, randomize: bool, profile: bool) -> None:
    env = NaoKickEnv(EnvConfig(randomize=randomize))
    timer = Timer()
    if profile:
        sim = env.sim
        sim.baseline = timer.wrap("controller (baseline: dynamics + QP)", sim.baseline)
        m = sim.metrics
        m.on_tick = timer.wrap("runner metrics per tick (contacts, CoP hull)", m.on_tick)
        m.on_timestep = timer.wrap("runner ball-contact check per substep", m.on_timestep)
        env._observation = timer.wrap("env observation", env._observation)
        env._tick_terms = timer.wrap("env reward terms (incl. the shared floor loads + CoP)", env._tick_terms)
        runner_mod.mujoco = _MujocoProxy(timer.wrap("MuJoCo mj_step (5 substeps)", mujoco.mj_step))
    steps, step_time, reset_time = 0, 0.0, 0.0
    for ep in range(episodes):
        t0 = time.perf_counter()
        env.reset(seed=ep)
        reset_time += time.perf_counter() - t0
        if profile:
            timer.total = {}  # count steps only
        t0, ep_steps = time.perf_counter(), 0
        while True:
            _, _, term, trunc, _ = env.step(np.zeros(env.action_space.shape))
            ep_steps += 1
            if term or trunc:
                break
        ep_time = time.perf_counter() - t0
        steps, step_time = steps + ep_steps, step_time + ep_time
        if profile and ep == episodes - 1:
            split = dict(timer.total)
    runner_mod.mujoco = mujoco
    print(f"episodes {episodes}, steps {steps}, randomize={randomize}, profile={profile}")
    print(f"  step: {steps / step_time:.0f} steps/s ({1e3 * step_time / steps:.2f} ms/step, "
          f"{steps / step_time * env.sim.dt:.1f}x real time)")  # fmt: skip
    print(f"  reset: {1e3 * reset_time / episodes:.1f} ms/episode (settle 0.2 s under the controller + plan)")
    print(f"  with resets: {steps / (step_time + reset_time):.0f} steps/s (what training sees)")
    if profile:
        total = sum(split.values())
        print(f"  split over the last episode ({ep_steps} steps, {1e3 * ep_time / ep_steps:.3f} ms/step), ms/step:")
        for name, t in sorted(split.items(), key=lambda kv: -kv[1]):
            print(f"    {name:48s} {1e3 * t / ep_steps:6.3f}")
        print(f"    {'(the rest: residual, info, apply glue)':48s} {1e3 * (ep_time - total) / ep_steps:6.3f}")
    n = 200
    t0 = time.perf_counter()
    for _ in range(n):
        env.sim.result()
    print(f"  sim.result() (kick metrics dict): {1e6 * (time.perf_counter() - t0) / n:.0f} us per call")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=5)
    ap.add_argument("--randomize", action="store_true")
    args = ap.parse_args()
    run(args.episodes, args.randomize, profile=False)
    run(max(2, args.episodes // 2), args.randomize, profile=True)


if __name__ == "__main__":
    main()
