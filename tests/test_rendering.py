"""Episodes rendered off-screen and shown as an animated GIF."""

import io
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from helpers import Episode, animate_episode, episode_gif, make_env, record_episode


def lean(obs):
    """Push the way the pole is falling: reaches CartPole-v1's 500-step limit."""
    return int(obs[2] + 0.5 * obs[3] > 0)


def test_a_recorded_episode_matches_a_plain_run():
    episode = record_episode(lean, seed=3)
    env = make_env()
    obs, _ = env.reset(seed=3)
    observations = [obs]
    for action in episode.actions:
        obs, *_ = env.step(int(action))
        observations.append(obs)
    np.testing.assert_array_equal(np.stack(observations), episode.observations)
    assert episode.frames.shape == (episode.steps + 1, 200, 300, 3) and episode.frames.dtype == np.uint8
    assert episode.steps == 500 and episode.truncated and not episode.terminated
    assert episode.total_reward == 500.0 and episode.fps == 50


def test_the_same_seed_replays_the_same_frames():
    a = record_episode("random", seed=11)
    b = record_episode("random", seed=11)
    c = record_episode("random", seed=12)
    np.testing.assert_array_equal(a.frames, b.frames)
    assert a.terminated and a.steps < 100
    assert not np.array_equal(a.observations[:5], c.observations[:5])


def test_the_gif_plays_in_real_time_and_stays_small():
    episode = record_episode(lean, seed=3)
    gif = episode_gif(episode)
    assert gif[:6] == b"GIF89a"
    image = Image.open(io.BytesIO(gif))
    assert image.size == (300, 200) and image.info["loop"] == 0
    # Identical consecutive frames are merged by the encoder, their delays added: the total
    # playing time is still one frame per 0.02 s, as CartPole's simulation step.
    total_ms = 0
    for i in range(image.n_frames):
        image.seek(i)
        total_ms += image.info["duration"]
    assert total_ms == 20 * (episode.steps + 1)
    assert len(gif) < 2_000_000 * 3 / 4  # under 2 MB once base64-encoded into a notebook


def test_frames_keep_the_track_line():
    frame = record_episode("random", seed=0, max_steps=1).frames[0]
    dark_rows = np.flatnonzero((frame.mean(axis=2) < 200).mean(axis=1) > 0.9)
    assert len(dark_rows) >= 1, "the horizontal track line should survive the downscaling"


def test_animate_episode_returns_a_gif_image():
    image = animate_episode("random", seed=1, max_steps=20)
    assert image.format == "gif" and image.data[:6] == b"GIF89a"
    recorded = record_episode("random", seed=1, max_steps=20)
    assert animate_episode(recorded).data == image.data


def test_bad_input_is_explained():
    with pytest.raises(ValueError, match="policy must be an agent, a function of the observation, or 'random'"):
        record_episode("walk", seed=0)
    with pytest.raises(ValueError, match=r"frames must be an array \(n, height, width, 3\) of uint8"):
        episode_gif(np.zeros((3, 4, 4), dtype=np.uint8))
    with pytest.raises(ValueError, match="seed must be at least 0"):
        record_episode("random", seed=-1)
    assert isinstance(record_episode("random", seed=0, max_steps=3), Episode)


def test_rendering_prints_nothing_to_stderr():
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SDL_", "PYGAME_"))}
    code = "import helpers; helpers.animate_episode('random', seed=0, max_steps=30)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == "" and proc.stdout == ""
