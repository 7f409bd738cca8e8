"""Headless rendering (MuJoCo offscreen; set ``MUJOCO_GL=egl`` on machines without a display)."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


class FrameRecorder:
    """Collects RGB frames of a MuJoCo scene and writes them as PNG or animated GIF.

    Args:
        model: MuJoCo model.
        camera: Camera name in the scene.
        width: Image width [px].
        height: Image height [px].

    """

    def __init__(self, model: mujoco.MjModel, camera: str = "side", width: int = 640, height: int = 480) -> None:
        self._renderer = mujoco.Renderer(model, height, width)
        self._camera = camera
        self.frames: list[np.ndarray] = []

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """Render one frame ``(height, width, 3)`` uint8 and keep it."""
        self._renderer.update_scene(data, camera=self._camera)
        frame = self._renderer.render().copy()
        self.frames.append(frame)
        return frame

    def save(self, path: Path | str, fps: float = 25.0) -> Path:
        """Write the frames: ``.png`` (last frame) or ``.gif`` (all frames at ``fps``)."""
        from PIL import Image

        if not self.frames:
            raise ValueError("no frames recorded")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        images = [Image.fromarray(f) for f in self.frames]
        if path.suffix == ".gif":
            images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
        else:
            images[-1].save(path)
        return path

    def close(self) -> None:
        """Free the renderer."""
        self._renderer.close()
