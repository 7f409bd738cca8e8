"""Headless rendering (MuJoCo offscreen; set ``MUJOCO_GL=egl`` on machines without a display)."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


#: File types :meth:`FrameRecorder.save` writes for a video (all frames).
VIDEO_SUFFIXES = (".gif", ".mp4")


class FrameRecorder:
    """Collects RGB frames of a MuJoCo scene and writes them as MP4, animated GIF or PNG.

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
        """Write the frames to ``path``, the format chosen by its suffix.

        ``.mp4``: all frames, H.264 (yuv420p, plays in browsers and players) through imageio-ffmpeg;
        ``.gif``: all frames, animated, looping; ``.png``: the last frame.

        Args:
            path: Output file (its folder is created).
            fps: Frame rate of a video [frames/s] (the simulation records one frame per 40 ms: 25).

        Returns:
            The path written.

        Raises:
            ValueError: No frames recorded, or a suffix other than ``.mp4``, ``.gif``, ``.png``.

        """
        if not self.frames:
            raise ValueError("no frames recorded")
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (*VIDEO_SUFFIXES, ".png"):
            raise ValueError(f"{str(path)!r}: frames are written as .mp4, .gif or .png")
        path.parent.mkdir(parents=True, exist_ok=True)
        if suffix == ".mp4":
            import imageio.v2 as imageio

            with imageio.get_writer(path, fps=fps, codec="libx264", pixelformat="yuv420p", quality=8) as writer:
                for frame in self.frames:
                    writer.append_data(frame)
            return path
        from PIL import Image

        images = [Image.fromarray(f) for f in self.frames]
        if suffix == ".gif":
            images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
        else:
            images[-1].save(path)
        return path

    def close(self) -> None:
        """Free the renderer."""
        self._renderer.close()


def has_display() -> bool:
    """Whether a display is available (``DISPLAY`` or ``WAYLAND_DISPLAY`` set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class SceneView:
    """The environment's view of a scene: offscreen RGB frames, or MuJoCo's passive viewer on a display.

    Args:
        model: MuJoCo model.
        data: Its data (what is drawn).
        camera: Camera name in the scene (offscreen frames).

    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, camera: str = "side") -> None:
        self._model, self._data, self._camera = model, data, camera
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None

    def rgb(self) -> np.ndarray:
        """One offscreen frame ``(480, 640, 3)`` uint8."""
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self._model, 480, 640)
        self._renderer.update_scene(self._data, camera=self._camera)
        return self._renderer.render().copy()

    def show(self) -> None:
        """Draw the current state in MuJoCo's passive viewer (opened on first use).

        Raises:
            RuntimeError: No display (``DISPLAY``/``WAYLAND_DISPLAY`` unset).

        """
        if self._viewer is None:
            if not has_display():
                raise RuntimeError(
                    "render_mode 'human' needs a display (DISPLAY or WAYLAND_DISPLAY is unset); "
                    "use render_mode='rgb_array' on headless machines"
                )
            from mujoco import viewer

            self._viewer = viewer.launch_passive(self._model, self._data)
        self._viewer.sync()

    def close(self) -> None:
        """Free the renderer and the viewer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
