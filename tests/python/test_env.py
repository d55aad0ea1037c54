"""The Gymnasium-style env and its batched form: the API contract, checked by hand (Gymnasium
itself is not installable on Debian 12)."""
import os

import numpy as np
import pytest

import skystop

WALL = os.path.join(os.path.dirname(__file__), "data", "wall.yaml")


def test_reset_and_step_follow_the_gymnasium_contract():
    env = skystop.Env(WALL, safety="on", frame_skip=5)
    obs, info = env.reset(seed=3)
    assert isinstance(info, dict)
    assert obs.shape == env.observation_space.shape == (13,)
    assert env.observation_space.contains(obs)
    assert env.action_space.shape == (4,)
    a = env.action_space.sample()
    assert env.action_space.contains(a)
    out = env.step(a)
    assert len(out) == 5
    obs, reward, terminated, truncated, info = out
    assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
    assert env.observation_space.contains(obs)
    assert info["t"] == pytest.approx(0.02)


def test_the_shield_intervenes_and_says_why():
    env = skystop.Env(WALL, safety="on", frame_skip=5)
    env.reset(seed=1)
    stops, intervened, refusals, done = [], 0, set(), False
    while not done:
        _, _, term, trunc, info = env.step([2.0, 0.0, 0.0, 0.0])
        done = term or trunc
        intervened += info["intervened"]
        if info["stop_issued"]:
            stops.append(info["stop"])
        if "refusal" in info:
            refusals.add(info["refusal"])
    assert trunc and not term and info["outcome"] == "timeout"  # held, never collided
    assert stops and stops[0]["kind"] in ("escape", "fallback") and stops[0]["trigger"]
    assert intervened > 0 and refusals


def test_without_the_shield_it_collides_and_terminates():
    env = skystop.Env(WALL, safety="off")
    env.reset(seed=1)
    total, done = 0.0, False
    while not done:
        _, r, term, trunc, info = env.step([2.0, 0.0, 0.0, 0.0])
        total += r
        done = term or trunc
    assert term and info["outcome"] == "collision" and total < 0


def test_same_seed_same_episode_and_the_next_seed_by_default():
    env = skystop.Env("forest", safety="on")
    o1, _ = env.reset(seed=7)
    r1 = [env.step([1.5, 0.2, 0.0, 5.0])[0] for _ in range(50)]
    o2, _ = env.reset(seed=7)
    r2 = [env.step([1.5, 0.2, 0.0, 5.0])[0] for _ in range(50)]
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(np.stack(r1), np.stack(r2))
    _, info = env.reset()
    assert info["seed"] == 8


def test_the_batch_flies_each_env_as_the_single_env_does():
    v = skystop.VectorEnv(3, WALL, safety="on", frame_skip=5, threads=2)
    obs, infos = v.reset(seed=10)
    assert obs.shape == (3, 13)
    singles = [skystop.Env(WALL, safety="on", frame_skip=5) for _ in range(3)]
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=10 + i)
        np.testing.assert_array_equal(o, obs[i])
    rng = np.random.default_rng(0)
    for _ in range(100):
        a = rng.uniform(-1, 2, size=(3, 4))
        obs, rew, term, trunc, _ = v.step(a)
        for i, e in enumerate(singles):
            o, r, te, tr, _ = e.step(a[i])
            np.testing.assert_array_equal(o, obs[i])
            assert r == rew[i] and te == term[i] and tr == trunc[i]


def test_bad_actions_are_refused():
    env = skystop.Env(WALL)
    env.reset(seed=1)
    for bad in ([1, 2, 3], [np.nan, 0, 0, 0], "abcd"):
        with pytest.raises((skystop.InputError, ValueError)):
            env.step(bad)
