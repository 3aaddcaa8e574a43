"""Pictures and films a person looks at: PNG frames, GIFs and MP4s of moves and climbs, plots.

Rendering uses PyBullet's TinyRenderer through `World.render`, so it works headless; Pillow writes
PNG and GIF, imageio-ffmpeg (which ships its own ffmpeg binary) MP4, matplotlib (Agg, headless)
the plots. Every file is written atomically, like every artifact.
"""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: no display on CI or the workers

import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402

from quadclimb.artifacts import atomic_write_bytes  # noqa: E402
from quadclimb.config import load_terrain, resolve_obstacle  # noqa: E402
from quadclimb.sim import World  # noqa: E402


class MediaDependencyError(RuntimeError):
    """An optional package needed for a media format is not installed (one-line message)."""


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


def _even_frames(frames: Sequence[np.ndarray]) -> np.ndarray:
    """(n, H, W, 3) uint8 with H and W padded to even sizes by repeating the last row/column
    (H.264 with yuv420p needs even dimensions)."""
    stack = np.stack([np.asarray(f, dtype=np.uint8) for f in frames])
    pad_h, pad_w = stack.shape[1] % 2, stack.shape[2] % 2
    if pad_h or pad_w:
        stack = np.pad(stack, ((0, 0), (0, pad_h), (0, pad_w), (0, 0)), mode="edge")
    return stack


def mp4_writer():
    """`imageio.v3`, once `imageio-ffmpeg` (the encoder binary its FFMPEG plugin runs) is
    known to be importable too; MediaDependencyError otherwise."""
    try:
        import imageio.v3 as iio
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        raise MediaDependencyError(
            "writing MP4 needs the Python packages imageio and imageio-ffmpeg "
            "(pip install imageio imageio-ffmpeg); --gif works without them"
        ) from None
    return iio


def save_mp4(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float) -> Path:
    """Write (H, W, 3) uint8 frames as an H.264 MP4 at `fps`, atomically (temporary file in the
    same folder, then rename). Needs `imageio` and `imageio-ffmpeg` (which ships the ffmpeg
    binary); raises MediaDependencyError naming them when they are missing."""
    iio = mp4_writer()
    if len(frames) == 0:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # ffmpeg picks the container from the extension, so the temporary keeps ".mp4".
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".mp4", dir=path.parent)
    os.close(fd)
    try:
        iio.imwrite(tmp, _even_frames(frames), plugin="FFMPEG", fps=float(fps), codec="libx264",
                    pixelformat="yuv420p", macro_block_size=1)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def save_learning_curve_png(history: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """The policy search's learning curve (objective and success rate per iteration, from the
    rows of `SearchState.history`) as a PNG, atomically."""
    iterations = [row["iteration"] for row in history]
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=110)
    ax.plot(iterations, [row["objective"] for row in history], marker="o", label="mean reward")
    ax.set_xlabel("hill-climbing iteration")
    ax.set_ylabel("PEGASUS objective (mean move reward)")
    ax2 = ax.twinx()
    ax2.plot(iterations, [100 * row["success_rate"] for row in history], color="tab:green", ls="--", label="success %")
    ax2.set_ylabel("moves reached (%)")
    ax2.set_ylim(0, 105)
    ax.grid(alpha=0.3)
    ax.set_title("Low-level policy search")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    return atomic_write_bytes(path, buffer.getvalue())


def render_start_pose(obstacle: str | Path, out: str | Path, width: int = 640, height: int = 480) -> Path:
    """Build the world for a terrain, stand the robot at its start pose, and save a PNG of
    `width` x `height` pixels seen by `World.default_camera`.

    `obstacle` is a path or a shipped obstacle name (`step4cm` or `step4cm.yaml`). Raises
    ConfigError for an unknown name or a bad file, before any simulator is built.
    """
    cfg = load_terrain(resolve_obstacle(obstacle))
    with World(cfg) as world:
        image = world.render(width=width, height=height)  # World() leaves it settled at the start
    return save_png(image, out)
