"""Record or check the kick's observable behaviour through its public entry points, bit for bit.

A refactoring must leave what a user sees unchanged. This records, from the public surfaces only:

- ``kicks.json``: ``nao-kick kick --json`` for the kick cases of ``docs/results.md`` (thesis cases and ball
  kicks);
- ``episodes.json`` + ``observations.npz``: zero-action ``NaoKick-v0`` and ``NaoKickRandomized-v0``
  episodes (every observation, reward and info);
- ``benchmark/``: ``results.json``, ``paired.json`` and ``episodes.json`` of
  ``python -m eval.benchmark --episodes 20 --seed 0 --policy policies/trained/residual_ppo``
  (with ``--benchmark``).

Wall-clock timings are left out. ``check`` compares a fresh recording with a stored one and exits 1 on the
first difference, naming it.

Usage::

    python tools/behaviour_snapshot.py record DIR [--benchmark]
    python tools/behaviour_snapshot.py check DIR [--benchmark]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checkout this file sits in, whatever else is installed
S = 0.5**0.5
#: ``nao-kick kick`` arguments of the kick cases.
KICK_CASES = [
    ["--foot", "right", "--foot-target", "0.08", "-0.06", "0.04", "--velocity", "0.3", "0", "0"],
    ["--foot", "right", "--foot-target", "0.0", "-0.06", "0.04", "--velocity", "0.3", "0", "0"],
    ["--foot", "right", "--foot-target", "0.0", "-0.06", "0.04", "--velocity", "0", "0.3", "0"],
    ["--foot", "right", "--foot-target", "0.03", "0", "0", "--velocity", "0.2", "0", "0"],
    ["--foot", "left", "--foot-target", "0", "0.03", "0", "--velocity", "0", "0.2", "0"],
    ["--foot", "left", "--foot-target", "0.02", "0.02", "0", "--velocity", "0.1", "0.1", "0"],
    ["--foot", "right", "--ball", "0.2", "-0.055", "0.05", "--velocity", "1.0", "0", "0"],
    ["--foot", "left", "--ball", "0.2", "0.055", "0.05", "--velocity", "1.0", "0", "0"],
    ["--foot", "right", "--ball", "0.2", "-0.02", "0.05", "--velocity", repr(S), repr(S), "0"],
    ["--foot", "left", "--ball", "0.2", "0.02", "0.05", "--velocity", repr(S), repr(-S), "0"],
    ["--foot", "right", "--ball", "0.2", "-0.12", "0.05", "--velocity", repr(0.5 * S), repr(-0.5 * S), "0"],
    ["--foot", "left", "--ball", "0.2", "0.12", "0.05", "--velocity", repr(0.5 * S), repr(0.5 * S), "0"],
    ["--foot", "auto", "--ball", "0.2", "-0.055", "0.05", "--velocity", "1.0", "0.2", "0"],
]
#: Zero-action episodes: (environment id, reset seed).
EPISODES = [("NaoKick-v0", 0), ("NaoKick-v0", 1), ("NaoKick-v0", 7), ("NaoKickRandomized-v0", 0),
            ("NaoKickRandomized-v0", 3)]  # fmt: skip
#: Keys that hold wall-clock timings.
TIMING_KEYS = {"qp_time_ms", "wall_time_s", "plan_solve_time_ms", "solve_time_ms", "wall_s"}


def _clean(obj):
    """JSON-ready copy of ``obj`` without timing keys (numpy to lists, tuples to lists)."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items() if k not in TIMING_KEYS}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return repr(obj)
    return obj


def record_kicks() -> list[dict]:
    """``nao-kick kick --json`` of every case, in-process (the CLI's own ``main``)."""
    from nao_kick_cli.cli import main

    out = []
    for args in KICK_CASES:
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            code = main(["kick", *args, "--json"])
        out.append({"args": args, "exit": code, "result": _clean(json.loads(buf.getvalue()))})
    return out


def record_episodes() -> tuple[list[dict], dict[str, np.ndarray]]:
    """Zero-action episodes: rewards and infos (JSON) and observations (arrays)."""
    import gymnasium as gym

    import nao_kick_env  # noqa: F401  (registers the environments)

    records, arrays = [], {}
    for env_id, seed in EPISODES:
        env = gym.make(env_id)
        obs, info = env.reset(seed=seed)
        observations, rewards, infos = [obs], [], [_clean(info)]
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, np.float32))
            observations.append(obs)
            rewards.append(float(reward))
            infos.append(_clean(info))
            done = terminated or truncated
        env.close()
        key = f"{env_id}:{seed}"
        arrays[key] = np.asarray(observations)
        records.append({"env": env_id, "seed": seed, "rewards": rewards, "infos": infos})
    return records, arrays


def record_benchmark(out: Path) -> None:
    """Run the 20-episode benchmark of both controllers into ``out`` (results, paired, episodes)."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "eval.benchmark", "--episodes", "20", "--seed", "0", "--out", tmp,
               "--policy", str(ROOT / "policies/trained/residual_ppo"), "--no-progress"]  # fmt: skip
        subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
        out.mkdir(parents=True, exist_ok=True)
        for name in ("results.json", "paired.json", "episodes.json"):
            data = _clean(json.loads((Path(tmp) / name).read_text()))
            (out / name).write_text(json.dumps(data, indent=1, sort_keys=True))


def record(out: Path, benchmark: bool) -> None:
    """Write a full recording into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "kicks.json").write_text(json.dumps(record_kicks(), indent=1, sort_keys=True))
    records, arrays = record_episodes()
    (out / "episodes.json").write_text(json.dumps(records, indent=1, sort_keys=True))
    np.savez_compressed(out / "observations.npz", **{k.replace(":", "__"): v for k, v in arrays.items()})
    if benchmark:
        record_benchmark(out / "benchmark")


def _first_difference(a, b, path: str = "") -> str | None:
    """Where two JSON values first differ (``None`` when equal)."""
    if type(a) is not type(b):
        return f"{path}: {a!r} != {b!r}"
    if isinstance(a, dict):
        if set(a) != set(b):
            return f"{path}: keys {sorted(set(a) ^ set(b))} differ"
        for k in a:
            d = _first_difference(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            d = _first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} != {b!r}"


def check(stored: Path, benchmark: bool) -> list[str]:
    """Record afresh and compare with ``stored``; return the differences (empty: identical)."""
    with tempfile.TemporaryDirectory() as tmp:
        fresh = Path(tmp)
        record(fresh, benchmark)
        names = ["kicks.json", "episodes.json"]
        if benchmark:
            names += [f"benchmark/{n}" for n in ("results.json", "paired.json", "episodes.json")]
        problems = []
        for name in names:
            d = _first_difference(json.loads((stored / name).read_text()), json.loads((fresh / name).read_text()))
            if d:
                problems.append(f"{name}{d}")
        old, new = np.load(stored / "observations.npz"), np.load(fresh / "observations.npz")
        if set(old.files) != set(new.files):
            problems.append(f"observations.npz: episodes {sorted(set(old.files) ^ set(new.files))} differ")
        for k in old.files:
            if k in new.files and (old[k].shape != new[k].shape or not np.array_equal(old[k], new[k])):
                problems.append(f"observations.npz: {k} differs")
        return problems


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("record", "check"))
    ap.add_argument("dir", type=Path)
    ap.add_argument("--benchmark", action="store_true", help="also the 20-episode benchmark (about 1 min)")
    args = ap.parse_args(argv)
    if args.action == "record":
        record(args.dir, args.benchmark)
        print(f"recorded {args.dir}")
        return 0
    problems = check(args.dir, args.benchmark)
    for p in problems:
        print(p)
    print("identical" if not problems else f"{len(problems)} differences")
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
