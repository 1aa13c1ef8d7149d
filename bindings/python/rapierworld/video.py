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


def record(task: str, out: pathlib.Path, *, module: str | None = None, seed: int = 0, steps: int = 200,
           size: int = 320, every: int = 2, fps: int | None = None) -> dict:
    """Runs the scripted controller for `steps` env steps, keeps every `every`-th frame and writes
    them to `out`. Returns a summary (frames written, first success step)."""
    from . import scripted_action

    if steps < 1 or every < 1:
        raise ValueError("steps and every must be positive")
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
    if out.suffix.lower() == ".gif":
        imageio.mimsave(out, [np.asarray(f) for f in frames], duration=1000 / fps, loop=0)
    else:
        try:
            imageio.mimsave(out, frames, fps=fps)
        except Exception as e:  # noqa: BLE001 - imageio reports a missing backend with various types
            raise RuntimeError(f"cannot write {out.suffix} (for MP4 install imageio-ffmpeg): {e}") from e
    return {"frames": len(frames), "first_success": first_success, "path": str(out)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m rapierworld.video", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="drawer-open", help="drawer-open, drawer-close, window-open or window-close")
    p.add_argument("--module", default=None, help="reach or pull-lever (default: the whole task)")
    p.add_argument("--seed", type=int, default=0, help="reset seed (fixes the task vector)")
    p.add_argument("--steps", type=int, default=200, help="env steps to run (at most the 500-step horizon)")
    p.add_argument("--size", type=int, default=320, help="image width and height in pixels")
    p.add_argument("--every", type=int, default=2, help="keep every N-th frame")
    p.add_argument("--fps", type=int, default=None, help="playback frames per second (default: real time)")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("episode.gif"), help="output file (.gif or .mp4)")
    args = p.parse_args(argv)
    try:
        summary = record(args.task, args.out, module=args.module, seed=args.seed, steps=args.steps,
                         size=args.size, every=args.every, fps=args.fps)
    except (ValueError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {summary['path']}: {summary['frames']} frames, first success at step {summary['first_success']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
