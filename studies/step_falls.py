"""Which part of the model mismatch makes the kicks after a step fall: each source taken out, episode by episode.

Usage::

    python -m studies.step_falls [--episodes 200] [--seed 99] [--sources latency,mass_com,...]

Runs the model-based kick (zero residual) with ``StepConfig.enabled`` on, in the benchmark's ``randomized``
condition, on the episodes of ``--seed`` (99: the validation episodes). First with the whole mismatch: for
every episode whose kick came after a step it prints whether it fell, when (the plan tick against lift-off,
impact and touch-down), whether the kick was planned again from the measured stance after the landing or ran
the kick planned before the step, and the landing error. Then it runs the kicks after a step that fell again,
each time with one source of the mismatch put back to its nominal value *in the same draw* (the draw itself
and the generator's stream are unchanged, so the request, the ball and every other source are the same), and
counts the falls that source's removal prevents. A source whose removal prevents most falls is what the
kick after a step does not bear.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable

import numpy as np

import nao_kick_env.mismatch as mm
from eval.episodes import env_config, episode_seed, with_steps
from nao_kick.planner import InfeasibleRequest
from nao_kick_env.env import NaoKickEnv

#: Each source and how it returns to nominal in a drawn :class:`~nao_kick_env.mismatch.Mismatch`.
SOURCES: dict[str, dict[str, Callable[[mm.Mismatch], object]]] = {
    "latency": {"latency_substeps": lambda m: 0, "latency_s": lambda m: 0.0},
    "ball": {"ball_offset": lambda m: np.zeros(3)},
    "mass_com": {
        "mass_scale": lambda m: np.ones_like(m.mass_scale), "com_offset": lambda m: np.zeros_like(m.com_offset),
    },
    "friction": {"friction_scale": lambda m: (1.0, 1.0)},
    "strength": {"servo_strength": lambda m: np.ones_like(m.servo_strength)},
    "no_load_speed": {"no_load_scale": lambda m: np.ones_like(m.no_load_scale)},
    "servo_gains": {"servo_stiffness": lambda m: np.ones_like(m.servo_stiffness)},
    "rotor_inertia": {"rotor_inertia_scale": lambda m: np.ones_like(m.rotor_inertia_scale)},
    "joint_friction": {"joint_friction_scale": lambda m: np.ones_like(m.joint_friction_scale)},
}  # fmt: skip


def make_env() -> NaoKickEnv:
    """The ``randomized`` benchmark environment with steps enabled."""
    return NaoKickEnv(with_steps(env_config("randomized", None)))


def episode(env: NaoKickEnv, seed: int, nominal: tuple[str, ...] = ()) -> dict | None:
    """One zero-residual episode with the sources ``nominal`` put back to nominal; ``None`` if refused."""
    draw = mm.draw

    def partly_nominal(*args, **kwargs) -> mm.Mismatch:
        m = draw(*args, **kwargs)
        fields = {k: f(m) for name in nominal for k, f in SOURCES[name].items()}
        return dataclasses.replace(m, **fields)

    mm.draw = partly_nominal
    try:
        obs, _ = env.reset(seed=seed)
    except InfeasibleRequest:
        return None
    finally:
        mm.draw = draw
    sim = env.sim
    fell_tick = None
    done = False
    zero = np.zeros(env.action_space.shape)
    while not done:
        obs, _, terminated, truncated, _ = env.step(zero)
        done = terminated or truncated
        if fell_tick is None and sim.fell:
            fell_tick = sim.phase_tick
    plan, step = sim.plan, sim.step_record
    return {
        "seed": seed,
        "stepped": step is not None,
        "fell": bool(sim.fell),
        "fell_tick": fell_tick,
        "lift": plan.lift_index,
        "impact": plan.impact_index,
        "touchdown": plan.touchdown_index,
        "replanned": None if step is None else bool(step["replanned"]),
        "landing_error_mm": None if step is None else 1e3 * float(np.max(np.abs(step["landing_error_m"]))),
        "foot": plan.kick_foot,
    }


def main(argv: list[str] | None = None) -> int:
    """Print the episodes and the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=99)
    ap.add_argument("--sources", default=",".join(SOURCES), help=f"comma-separated subset of {list(SOURCES)}")
    args = ap.parse_args(argv)
    sources = args.sources.split(",")
    unknown = set(sources) - set(SOURCES)
    if unknown:
        raise SystemExit(f"--sources: unknown {sorted(unknown)}, expected some of {list(SOURCES)}")
    env = make_env()
    runs = [episode(env, episode_seed(args.seed, i)) for i in range(args.episodes)]
    kicked = [r for r in runs if r is not None]
    stepped = [r for r in kicked if r["stepped"]]
    fallen = [r for r in stepped if r["fell"]]
    print(f"{args.episodes} requests, seed {args.seed}, randomized, steps on: refused {len(runs) - len(kicked)}, "
          f"kicked {len(kicked)}, after a step {len(stepped)}, of which fell {len(fallen)}; from the stance fell "
          f"{sum(r['fell'] for r in kicked if not r['stepped'])} of {len(kicked) - len(stepped)}\n")  # fmt: skip
    for label, group in (("fell", fallen), ("stood", [r for r in stepped if not r["fell"]])):
        rep = [r["replanned"] for r in group]
        err = [r["landing_error_mm"] for r in group]
        print(
            f"after a step, {label}: {len(group)}; replanned after the landing {sum(rep)}, the kick planned before"
            f" the step {len(rep) - sum(rep)}; landing error median {np.median(err) if err else float('nan'):.1f} mm"
        )
    print("\n| seed | foot | replanned | landing error [mm] | fell at tick | lift-off | impact | touch-down |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in fallen:
        print(f"| {r['seed']} | {r['foot']} | {r['replanned']} | {r['landing_error_mm']:.1f} | {r['fell_tick']} | "
              f"{r['lift']} | {r['impact']} | {r['touchdown']} |")  # fmt: skip
    print(f"\n| source put back to nominal | falls of the {len(fallen)} prevented |\n| --- | --- |")
    for name in sources:
        again = [episode(env, r["seed"], (name,)) for r in fallen]
        prevented = sum(a is not None and not a["fell"] for a in again)
        print(f"| {name} | {prevented} |", flush=True)
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
