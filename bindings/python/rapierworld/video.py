"""Writes a GIF or an MP4 of a scripted episode, rendered in Rust.

The rule of ``rapierworld eval --video`` too: the suffix picks the format, MP4 needs an ffmpeg (here through
imageio-ffmpeg, ``pip install imageio-ffmpeg``, which finds its own or the one ``IMAGEIO_FFMPEG_EXE`` names), and
whatever would refuse the file (the suffix, no ffmpeg, a place that takes no file) is found before rendering.

    python -m rapierworld.video --task drawer-open --out drawer-open.gif
    python -m rapierworld.video --task window-close --module reach --steps 120 --size 320 --out reach.gif
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import imageio.v2 as imageio
import numpy as np

from .envs import RENDER_FPS, RapierWorldEnv

FORMATS = (".gif", ".mp4")


def ffmpeg_available() -> bool:
    """Whether imageio can write MP4: imageio-ffmpeg is installed."""
    import importlib.util

    return importlib.util.find_spec("imageio_ffmpeg") is not None


def part_file(out: pathlib.Path) -> pathlib.Path:
    """Where the frames are written first (``name.part.gif`` for ``name.gif``), renamed to ``out`` once complete:
    creating it before rendering shows that the place takes a file, and a failure leaves ``out`` as it was."""
    part = out.with_suffix(".part" + out.suffix)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        part.touch()
    except OSError as e:
        raise ValueError(f"cannot write {out}: {e}") from e
    return part


def record(task: str, out: pathlib.Path, *, module: str | None = None, seed: int = 0, steps: int = 500,
           size: int = 320, every: int = 2, fps: int | None = None) -> dict:
    """Runs the scripted controller for `steps` env steps (default: the whole 500-step episode), keeps every
    `every`-th frame and writes them to `out` (.gif or .mp4). Returns a summary: frames rendered, frames the file
    holds (a GIF stores a run of identical frames, the hand at rest, as one longer frame), first success step
    (None if none)."""
    if steps < 1 or every < 1:
        raise ValueError("steps and every must be positive")
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(f"the output file must end in {' or '.join(FORMATS)}, got {out.name!r}")
    if suffix == ".mp4" and not ffmpeg_available():
        raise ValueError("MP4 needs ffmpeg through imageio-ffmpeg, which is not installed: pip install imageio-ffmpeg; "
                         "or write a .gif")
    env = RapierWorldEnv(task, module=module, render_mode="rgb_array", width=size, height=size)
    part = part_file(out)
    try:
        summary = _record_into(env, task, module, seed, steps, every, fps, part, suffix)
    except BaseException:
        part.unlink(missing_ok=True)
        raise
    part.replace(out)
    return dict(summary, path=str(out))


def _record_into(env: RapierWorldEnv, task: str, module: str | None, seed: int, steps: int, every: int,
                 fps: int | None, part: pathlib.Path, suffix: str) -> dict:
    """The episode's frames written to ``part`` in the format of ``suffix``; the summary without the path."""
    from . import scripted_action

    obs, _ = env.reset(seed=seed)
    frames = [env.render()]
    first_success = None
    for t in range(steps):
        obs, _, terminated, truncated, info = env.step(scripted_action(task, obs, module))
        if info["success"] and first_success is None:
            first_success = t + 1
        if (t + 1) % every == 0:
            frames.append(env.render())
        if terminated or truncated:
            break
    fps = fps or max(1, RENDER_FPS // every)
    frames = [np.asarray(f) for f in frames]
    written = len(frames)
    if suffix == ".gif":
        imageio.mimsave(part, frames, duration=1000 / fps, loop=0)
        # the GIF writer (Pillow) merges a run of identical frames into one longer frame: count what the file holds
        from PIL import Image

        with Image.open(part) as gif:
            written = gif.n_frames
    else:
        # H.264 in yuv420p, which every player reads (an odd size is scaled to the even one yuv420p needs)
        imageio.mimsave(part, frames, fps=fps, codec="libx264", pixelformat="yuv420p", macro_block_size=2)
    return {"frames": len(frames), "frames_written": written, "first_success": first_success, "steps": t + 1}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m rapierworld.video", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="drawer-open", help="drawer-open, drawer-close, window-open or window-close")
    p.add_argument("--module", default=None, help="reach or pull-lever (default: the whole task)")
    p.add_argument("--seed", type=int, default=0, help="reset seed (fixes the task vector; default 0)")
    p.add_argument("--steps", type=int, default=500,
                   help="env steps to run (default 500: the whole episode; the episode ends there)")
    p.add_argument("--size", type=int, default=320, help="image width and height in pixels (default 320)")
    p.add_argument("--every", type=int, default=2, help="keep every N-th frame (default 2)")
    p.add_argument("--fps", type=int, default=None, help="playback frames per second (default: real time)")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("episode.gif"),
                   help="output file, .gif or .mp4 (default episode.gif)")
    args = p.parse_args(argv)
    try:
        summary = record(args.task, args.out, module=args.module, seed=args.seed, steps=args.steps,
                         size=args.size, every=args.every, fps=args.fps)
    except (ValueError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    first = summary["first_success"]
    success = f"first success at step {first}" if first else f"no success in {summary['steps']} steps"
    merged = "" if summary["frames_written"] == summary["frames"] else \
        f", {summary['frames_written']} in the file (runs of identical frames are one longer frame)"
    print(f"wrote {summary['path']}: {summary['frames']} frames rendered{merged}; {success}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
