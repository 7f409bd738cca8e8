"""Inference time per control tick of the exported ONNX actor against the torch policy, on one CPU core.

Run: ``MUJOCO_GL=egl .venv/bin/python benchmarks/bench_onnx.py [--run policies/trained/residual_ppo] [--calls 5000]``

Exports the run (``policies.export``) to a temporary directory, records observations from a nominal and a
randomized episode, then calls each policy once per observation, one observation at a time (as the control
loop does), cycling through them ``--calls`` times after a warm-up:

- ``onnx``: :class:`policies.onnx_policy.OnnxPolicy` (onnxruntime, ``intra_op_num_threads=1``);
- ``torch (ResidualPolicy)``: what the benchmark runs from a run directory (VecNormalize in numpy + SB3
  ``predict``), ``torch.set_num_threads(1)``;
- ``torch (actor forward)``: the same normalisation and only the actor's forward pass under ``no_grad``
  (no SB3 bookkeeping), the lower bound of the torch path.

Also prints the largest difference between the ONNX and the torch actions on the recorded observations.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch._dynamo  # noqa: E402, F401  (imports triton before any MuJoCo GL context)


def record(run: Path) -> np.ndarray:
    from eval.episodes import make_env
    from policies.residual import load_policy

    policy = load_policy(run)
    out = []
    for condition, seed in (("nominal", 1), ("randomized", 2)):
        env = make_env(condition, str(run))
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            out.append(obs)
            obs, _, term, trunc, _ = env.step(policy(obs))
            done = term or trunc
        env.close()
    return np.array(out, dtype=np.float32)


def time_calls(fn, observations: np.ndarray, calls: int, warmup: int = 200) -> np.ndarray:
    n = len(observations)
    for i in range(warmup):
        fn(observations[i % n])
    t = np.empty(calls)
    for i in range(calls):
        obs = observations[i % n]
        t0 = time.perf_counter()
        fn(obs)
        t[i] = time.perf_counter() - t0
    return t * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", type=Path, default=Path("policies/trained/residual_ppo"))
    ap.add_argument("--calls", type=int, default=5000)
    args = ap.parse_args()
    from policies.export import export_run
    from policies.onnx_policy import OnnxPolicy
    from policies.residual import load_policy

    torch.set_num_threads(1)
    observations = record(args.run)
    with tempfile.TemporaryDirectory() as tmp:
        onnx_path, _ = export_run(args.run, Path(tmp) / "policy.onnx")
        onnx_policy = OnnxPolicy(onnx_path, threads=1)
        torch_policy = load_policy(args.run)
        actor = torch_policy.model.policy

        def forward(obs: np.ndarray) -> np.ndarray:
            with torch.no_grad():
                x = torch.as_tensor(torch_policy.normalize(obs)).unsqueeze(0)
                return actor.get_distribution(x).mode().clamp(-1, 1).numpy()[0]

        diff = max(float(np.abs(onnx_policy(o) - torch_policy(o)).max()) for o in observations)
        print(f"{len(observations)} recorded observations; max |onnx - torch| action difference {diff:.2e}")
        load = os.getloadavg()[0]
        print(f"{args.calls} calls each, one observation per call, 1 thread; load average {load:.2f}")
        for name, fn in (("onnx", onnx_policy), ("torch (ResidualPolicy)", torch_policy),
                         ("torch (actor forward)", forward)):  # fmt: skip
            t = time_calls(fn, observations, args.calls)
            print(f"{name:>24}: median {np.median(t):7.1f} us, p99 {np.percentile(t, 99):7.1f} us per tick")


if __name__ == "__main__":
    main()
