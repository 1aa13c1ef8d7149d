"""Writes a GIF (or MP4, with imageio-ffmpeg installed) of a scripted episode, rendered in Rust.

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


def record(task: str, out: pathlib.Path, *, module: str | None = None, seed: int = 0, steps: int = 500,
           size: int = 320, every: int = 2, fps: int | None = None) -> dict:
    """Runs the scripted controller for `steps` env steps (default: the whole 500-step episode), keeps every
    `every`-th frame and writes them to `out` (.gif or .mp4). Returns a summary: frames rendered, frames the file
    holds (a GIF stores a run of identical frames, the hand at rest, as one longer frame), first success step
    (None if none)."""
    from . import scripted_action

    if steps < 1 or every < 1:
        raise ValueError("steps and every must be positive")
    if out.suffix.lower() not in FORMATS:
        raise ValueError(f"the output file must end in {' or '.join(FORMATS)}, got {out.name!r}")
    env = RapierWorldEnv(task, module=module, render_mode="rgb_array", width=size, height=size)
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
    out.parent.mkdir(parents=True, exist_ok=True)
    frames = [np.asarray(f) for f in frames]
    written = len(frames)
    if out.suffix.lower() == ".gif":
        imageio.mimsave(out, frames, duration=1000 / fps, loop=0)
        # the GIF writer (Pillow) merges a run of identical frames into one longer frame: count what the file holds
        from PIL import Image

        with Image.open(out) as gif:
            written = gif.n_frames
    else:
        try:
            imageio.mimsave(out, frames, fps=fps)
        except Exception as e:  # noqa: BLE001 - imageio reports a missing backend with various types
            raise RuntimeError(f"cannot write {out.suffix} (for MP4 install imageio-ffmpeg): {e}") from e
    return {"frames": len(frames), "frames_written": written, "first_success": first_success, "steps": t + 1,
            "path": str(out)}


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
