"""Pictures a person looks at: a frame of the robot on its terrain, GIFs of moves and climbs.

Rendering uses PyBullet's TinyRenderer through `World.render`, so it works headless; Pillow writes
the PNG and GIF files (atomically, like every artifact)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from quadclimb.artifacts import atomic_write_bytes


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an (H, W, 3) uint8 RGB image as a PNG file (atomically); return the path."""
    buffer = io.BytesIO()
    Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buffer, format="PNG")
    return atomic_write_bytes(path, buffer.getvalue())


def save_gif(frames: Sequence[np.ndarray], path: str | Path, fps: float = 20.0) -> Path:
    """Write (H, W, 3) uint8 RGB frames as a looping GIF at `fps` frames per second; the last
    frame is held for a second so the end pose can be seen."""
    if not frames:
        raise ValueError("no frames to write")
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)).convert("P", palette=Image.Palette.ADAPTIVE) for f in frames]
    frame_ms = max(int(round(1000.0 / fps)), 20)
    durations = [frame_ms] * (len(images) - 1) + [1000]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=durations, loop=0)
    return atomic_write_bytes(path, buffer.getvalue())


def render_start_pose(obstacle: str | Path, out: str | Path, width: int = 640, height: int = 480) -> Path:
    """Build the world for a terrain, stand the robot at its start pose, and save a PNG of
    `width` x `height` pixels seen by `World.default_camera`.

    `obstacle` is a path or a shipped obstacle name (`step4cm` or `step4cm.yaml`). Raises
    ConfigError for an unknown name or a bad file, before any simulator is built.
    """
    from quadclimb.config import load_terrain, resolve_obstacle

    cfg = load_terrain(resolve_obstacle(obstacle))
    # Imported only now: importing pybullet prints a banner on stdout, which a bad --obstacle
    # should not add to its one-line error.
    from quadclimb.sim import World

    with World(cfg) as world:
        image = world.render(width=width, height=height)  # World() leaves it settled at the start
    return save_png(image, out)
