"""The main job: simulate the NAO V5 standing in ``stand`` and write a picture and a short GIF of it.

Usage: ``python -m nao_kick_env.demo --out out/demo``
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mujoco
import numpy as np

from nao_kick_env.render import FrameRecorder
from nao_kick_env.sim import load_scene


def main(argv: list[str] | None = None) -> int:
    """Run the stand demo; print a JSON summary."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out/demo"))
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args(argv)
    model, data = load_scene()
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    rec = FrameRecorder(model)
    sole = [model.site(s).id for s in ("l_sole", "r_sole")]
    start = None
    steps_per_frame = int(round(0.04 / model.opt.timestep))
    for k in range(int(args.seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)
        if k == 100:
            start = data.site_xpos[sole].copy()
        if k % steps_per_frame == 0:
            rec.render(data)
    gif = rec.save(args.out / "stand.gif")
    png = rec.save(args.out / "stand.png")
    rec.close()
    torso = model.body("torso").id
    summary = {
        "sim_time_s": data.time,
        "foot_drift_mm": float(np.linalg.norm(data.site_xpos[sole] - start, axis=1).max() * 1e3),
        "torso_tilt_deg": float(np.degrees(np.arccos(np.clip(data.xmat[torso][8], -1, 1)))),
        "files": [str(png), str(gif)],
    }
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
