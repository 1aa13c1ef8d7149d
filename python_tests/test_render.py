"""rgb_array rendering (Rust ray casting through parry) and the video command."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys
import warnings

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np
import pytest
from conftest import make, requirement

import rapierworld


def test_render_shape_dtype_and_content(task):
    env = make(task, render_mode="rgb_array", width=96, height=64)
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (64, 96, 3) and img.dtype == np.uint8
    # a lit scene, not a blank frame: many distinct colours, table and background both present
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50
    assert img.std() > 10


def test_two_different_states_give_different_images(task):
    env = make(task, render_mode="rgb_array", width=80, height=80)
    obs, _ = env.reset(seed=0)
    before = env.render()
    assert np.array_equal(before, env.render())  # same state, same image
    for _ in range(120):
        obs, *_ = env.step(rapierworld.scripted_action(task, obs))
    after = env.render()
    changed = np.any(before != after, axis=2).mean()
    assert changed > 0.005, changed


def test_default_size_is_metaworlds_480():
    env = make("window-open", render_mode="rgb_array")
    env.reset(seed=0)
    assert env.render().shape == (480, 480, 3)


def test_render_errors():
    env = make("drawer-open")
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        assert env.unwrapped.render() is None
    assert w
    raw = rapierworld.RapierWorldEnv("drawer-open", render_mode="rgb_array")
    with pytest.raises(rapierworld.ResetNeeded):
        raw.render()
    with pytest.raises(ValueError):
        rapierworld.RapierWorldEnv("drawer-open", render_mode="human")
    with pytest.raises(ValueError):
        rapierworld.RapierWorldEnv("drawer-open", render_mode="rgb_array", width=0)


@pytest.mark.parametrize(("env_id", "kwargs"), [("RapierWorld/window-close-v3", {}),
                                                 ("RapierWorld/MT1", {"env_name": "window-close-v3", "seed": 1})])
def test_make_refuses_human_rendering_at_construction(env_id, kwargs):
    # Gymnasium would otherwise swap in its HumanRendering wrapper, which fails only at reset() without pygame
    with pytest.raises(rapierworld.InvalidArgument, match="'human' is not supported.*'rgb_array'.*HumanRendering"):
        gym.make(env_id, render_mode="human", **kwargs)
    with pytest.raises(rapierworld.InvalidArgument, match="render_mode must be None or 'rgb_array'"):
        gym.make_vec("RapierWorld/window-close-v3", num_envs=2, vectorization_mode="vector_entry_point",
                     render_mode="human")


def test_make_collects_frames_with_rgb_array_list():
    env = gym.make("RapierWorld/drawer-close-v3", render_mode="rgb_array_list", width=24, height=16)
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.action_space.sample())
    frames = env.render()
    assert len(frames) == 4 and all(f.shape == (16, 24, 3) for f in frames)  # the reset's frame and 3 steps'
    assert env.render() == []  # RenderCollection hands each frame out once


def test_video_command_writes_a_gif(tmp_path):
    out = tmp_path / "episode.gif"
    r = subprocess.run([sys.executable, "-m", "rapierworld.video", "--task", "window-close", "--steps", "40",
                        "--size", "48", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    frames = imageio.mimread(out)
    assert len(frames) == 21 and frames[0].shape[:2] == (48, 48)
    assert not np.array_equal(frames[0], frames[-1])
    assert "21 frames rendered" in r.stdout and "no success in 40 steps" in r.stdout, r.stdout
    bad = subprocess.run([sys.executable, "-m", "rapierworld.video", "--task", "door-open", "--out", str(out)],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "unknown task" in bad.stderr
    png = subprocess.run([sys.executable, "-m", "rapierworld.video", "--out", str(tmp_path / "b.png")],
                         capture_output=True, text=True, timeout=60)
    assert png.returncode == 2 and "must end in .gif or .mp4" in png.stderr and not (tmp_path / "b.png").exists()


def test_video_command_counts_the_frames_the_gif_holds(tmp_path):
    # the whole scripted episode (the default 500 steps): the hand rests after success, and a GIF stores a run of
    # identical frames as one; the printed count is what the file holds
    out = tmp_path / "whole.gif"
    r = subprocess.run([sys.executable, "-m", "rapierworld.video", "--task", "drawer-close", "--size", "32",
                        "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    rendered = int(re.search(r"(\d+) frames rendered", r.stdout).group(1))
    written = re.search(r"(\d+) in the file", r.stdout)
    assert rendered == 251 and "first success at step" in r.stdout, r.stdout
    assert len(imageio.mimread(out)) == (int(written.group(1)) if written else rendered), r.stdout


def test_video_writes_mp4_through_imageio_ffmpeg(tmp_path):
    requirement("imageio_ffmpeg")
    out = tmp_path / "episode.mp4"
    r = subprocess.run([sys.executable, "-m", "rapierworld.video", "--task", "window-open", "--steps", "20",
                        "--size", "48", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    frames = imageio.mimread(out)
    assert len(frames) == 11 and frames[0].shape == (48, 48, 3)
    assert not (tmp_path / "episode.part.mp4").exists()


def test_video_refuses_what_it_cannot_write_before_rendering(tmp_path, monkeypatch):
    # MP4 without imageio-ffmpeg, an unwritable place, a bad suffix: refused before any episode is rendered, and
    # nothing is left behind
    from rapierworld import video

    def no_rendering(*args, **kwargs):
        raise AssertionError("rendered before refusing")

    monkeypatch.setattr(video, "_record_into", no_rendering)
    monkeypatch.setattr(video, "ffmpeg_available", lambda: False)
    with pytest.raises(ValueError, match="MP4 needs ffmpeg through imageio-ffmpeg.*pip install imageio-ffmpeg"):
        video.record("drawer-open", tmp_path / "a.mp4")
    with pytest.raises(ValueError, match="cannot write /proc/a.gif"):
        video.record("drawer-open", pathlib.Path("/proc/a.gif"))
    with pytest.raises(ValueError, match="must end in .gif or .mp4"):
        video.record("drawer-open", tmp_path / "a.png")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_video_leaves_an_existing_file_as_it_was(tmp_path, monkeypatch):
    from rapierworld import video

    out = tmp_path / "keep.gif"
    out.write_bytes(b"the earlier video")

    def broken(*args, **kwargs):
        raise RuntimeError("the renderer broke")

    monkeypatch.setattr(video, "_record_into", broken)
    with pytest.raises(RuntimeError, match="renderer broke"):
        video.record("drawer-open", out)
    assert out.read_bytes() == b"the earlier video" and sorted(tmp_path.iterdir()) == [out]
