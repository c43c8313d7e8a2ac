"""Frames of a simulated run and their GIF.

:class:`Recorder` grabs a frame every ``every`` control cycles with
PyBullet's ``getCameraImage`` and its CPU TinyRenderer (no screen or GPU is
needed), at a low resolution so that rendering stays a small part of a
run; :func:`save_gif` writes the frames with Pillow.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["Recorder", "save_gif"]


class Recorder:
    """Camera and frame store for :func:`ikswitch.sim.execute`.

    ``every``: a frame every that many control cycles (240 Hz; the default 12
    gives 20 frames per simulated second, 50 ms each, which a GIF stores
    exactly: its frame delays are in hundredths of a second); ``size``: (width, height) pixels;
    the camera looks at ``target`` (world, m) from ``distance`` m, ``yaw`` and
    ``pitch`` degrees (PyBullet's debug-camera convention).
    """

    def __init__(self, every: int = 12, size=(320, 240), target=(0.15, 0.0, 0.25), distance: float = 2.0,
                 yaw: float = 60.0, pitch: float = -25.0):
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise ValueError(f"Recorder: every must be a positive number of cycles, got {every!r}")
        w, h = size
        if not (isinstance(w, int) and isinstance(h, int) and 16 <= w <= 1920 and 16 <= h <= 1080):
            raise ValueError(f"Recorder: size must be (width, height) in pixels, 16..1920 x 16..1080, got {size!r}")
        self.every = every
        self.size = (w, h)
        self.target, self.distance, self.yaw, self.pitch = tuple(target), float(distance), float(yaw), float(pitch)
        self.frames = []
        self._matrices = None

    @classmethod
    def for_task(cls, task, **kwargs) -> "Recorder":
        """A recorder whose camera frames the task's cell: it looks at the middle of the
        arms' bases and the object's start and goal positions (0.25 m up) from far
        enough to see every base (at least 2 m)."""
        bases = np.array([np.asarray(a.base_pose, dtype=float)[:3, 3] for a in task.arms])
        obj = np.array([np.asarray(task.start_pose, dtype=float)[:3, 3], np.asarray(task.goal_pose, dtype=float)[:3, 3]])
        pts = np.vstack([bases.mean(axis=0, keepdims=True), obj])
        centre = pts.mean(axis=0)
        everything = np.vstack([bases, obj])[:, :2]
        spread = max(float(np.linalg.norm(a - b)) for a in everything for b in everything)
        kwargs.setdefault("target", (float(centre[0]), float(centre[1]), 0.25))
        kwargs.setdefault("distance", max(2.0, 1.7 * spread))
        return cls(**kwargs)

    @property
    def fps(self) -> float:
        """Frames per simulated second, for real-time playback (240 Hz control)."""
        return 240.0 / self.every

    def maybe_capture(self, world, cycle: int) -> None:
        if cycle % self.every == 0:
            self.capture(world)

    def capture(self, world) -> None:
        c = world.client
        if self._matrices is None:
            w, h = self.size
            view = c.computeViewMatrixFromYawPitchRoll(self.target, self.distance, self.yaw, self.pitch, 0.0, 2)
            proj = c.computeProjectionMatrixFOV(fov=50.0, aspect=w / h, nearVal=0.05, farVal=10.0)
            self._matrices = (view, proj)
        view, proj = self._matrices
        w, h = self.size
        img = c.getCameraImage(w, h, viewMatrix=view, projectionMatrix=proj, renderer=world.p.ER_TINY_RENDERER,
                               shadow=0, flags=world.p.ER_NO_SEGMENTATION_MASK)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))
        self.frames.append(rgba[:, :, :3].copy())


def save_gif(frames, path, fps: float = 15.0) -> Path:
    """Write RGB frames ((h, w, 3) uint8 arrays) as an animated GIF at ``fps``."""
    from PIL import Image

    if not frames:
        raise ValueError("save_gif: no frames to write")
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise ValueError(f"save_gif: fps must be a positive number, got {fps!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # GIF delays are whole hundredths of a second (Pillow truncates): 1000 / fps ms
    # should be a multiple of 10 for real-time playback (Recorder's default is).
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    # One shared adaptive palette keeps the file small and the colours steady between frames.
    first = images[0].quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    pal = [im.quantize(palette=first, dither=Image.Dither.NONE) for im in images]
    pal[0].save(path, save_all=True, append_images=pal[1:], duration=int(round(1000.0 / fps)), loop=0,
                optimize=False)
    return path
