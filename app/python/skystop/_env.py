"""A Gymnasium-style env with the safety net as a shield, and its batched form.

The action is the operator's stick (forward, left, up, yaw_rate_deg: m/s, m/s, m/s, deg/s in
the heading frame, clipped to full stick); the safety module stands between it and the
controller exactly as in `skystop run`, and `info` says when and why it intervened.
"""

import math

import numpy as np

from . import _skystop

try:  # pragma: no cover - Gymnasium is not on Debian 12
    import gymnasium as _gym

    _EnvBase = _gym.Env
except Exception:  # pragma: no cover
    _gym = None
    _EnvBase = object

OBS_NAMES = ("x", "y", "z", "vx", "vy", "vz", "yaw", "goal_dx", "goal_dy", "goal_dz",
             "c_stop_min", "safety_state", "clearance")
"""The observation vector's entries, in order: true position (m) and velocity (m/s), heading
(rad), the goal relative to the vehicle (m), the least C_stop (capped at 10; 10 when nothing is
ahead), the supervisor's state (0 monitoring, 1 stopping, 2 holding) and the observed map's
clearance at the vehicle (m, capped at 5)."""

_STATES = ("monitoring", "stopping", "holding")
_PHASES = ("free", "stopping", "await_neutral", "neutral_hold", "refused", "hand_back")
_OUTCOMES = ("", "success", "collision", "timeout", "out_of_bounds")
_BONUS = np.array([0.0, 10.0, -10.0, 0.0, -5.0])
_C_CAP, _CLEAR_CAP = 10.0, 5.0


class Box:
    """A box of real vectors (the part of gymnasium.spaces.Box this env needs)."""

    def __init__(self, low, high, dtype=np.float64, names=None, seed=None):
        self.low = np.asarray(low, dtype=dtype)
        self.high = np.asarray(high, dtype=dtype)
        self.shape = self.low.shape
        self.dtype = np.dtype(dtype)
        self.names = tuple(names) if names is not None else None
        self._rng = np.random.default_rng(seed)

    def sample(self):
        """A uniform draw (infinite bounds draw from a unit normal)."""
        lo = np.where(np.isfinite(self.low), self.low, -1.0)
        hi = np.where(np.isfinite(self.high), self.high, 1.0)
        return self._rng.uniform(lo, hi).astype(self.dtype)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __contains__(self, x):
        return self.contains(x)

    def __repr__(self):
        return f"Box({self.low.tolist()}, {self.high.tolist()}, {self.shape}, {self.dtype})"


def _space(low, high, names):
    if _gym is not None:  # pragma: no cover
        return _gym.spaces.Box(np.asarray(low), np.asarray(high), dtype=np.float64)
    return Box(low, high, names=names)


class VectorEnv:
    """N envs flown in C++ threads per step() call (the batched form of Env).

    VectorEnv(n, world="forest", safety="on", frame_skip=5, max_time=None, overrides=None,
              faults=None, threads=None)

    reset(seed=None) -> (obs (n, 13), infos); step(actions (n, 4)) -> (obs, rewards, terminated,
    truncated, infos). Env i of a reset with seed s flies seed s + i. An env that has ended
    stays ended (its rows repeat, reward 0) until reset_one(i) or reset(); there is no
    auto-reset. `threads` defaults to the machine's cores.
    """

    def __init__(self, n, world="forest", safety="on", frame_skip=5, max_time=None,
                 overrides=None, faults=None, threads=None):
        if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= 4096:
            raise _skystop.InputError(f"n: expected an integer in [1, 4096], got {n!r}")
        if not isinstance(frame_skip, int) or isinstance(frame_skip, bool) or not 1 <= frame_skip <= 10000:
            raise _skystop.InputError(f"frame_skip: expected an integer in [1, 10000], got {frame_skip!r}")
        if threads is None:
            import os
            threads = os.cpu_count() or 1
        if not isinstance(threads, int) or isinstance(threads, bool):
            raise _skystop.InputError(f"threads: expected an integer, got {threads!r}")
        worlds = list(world) if isinstance(world, (list, tuple)) else [world] * n
        if len(worlds) != n:
            raise _skystop.InputError(f"world: expected one world or {n}, got {len(worlds)}")
        self.num_envs = n
        self.frame_skip = frame_skip
        self.safety = safety
        self._batch = _skystop._Batch(worlds, safety, max_time, overrides, faults, threads)
        f, l, u, y = self._batch.teleop(0)
        self.single_action_space = _space([-f, -l, -u, -y], [f, l, u, y],
                                          ("forward", "left", "up", "yaw_rate_deg"))
        inf = math.inf
        self.single_observation_space = _space(
            [-inf] * 6 + [-math.pi] + [-inf] * 3 + [-_C_CAP, 0.0, 0.0],
            [inf] * 6 + [math.pi] + [inf] * 3 + [_C_CAP, 2.0, _CLEAR_CAP], OBS_NAMES)
        self._lo = np.asarray(self.single_action_space.low, dtype=np.float64)
        self._hi = np.asarray(self.single_action_space.high, dtype=np.float64)
        self._dist = np.zeros(n)
        self._stops = [0] * n
        self._ended = [False] * n

    def _one(self, i):
        o = self._batch.obs(i)
        return o, self._batch.fill()[0][i]

    def reset_one(self, i, seed):
        """A new trial in slot i with this seed; returns (obs, info)."""
        self._batch.reset(i, seed)
        o, vec = self._one(i)
        self._dist[i] = float(np.linalg.norm(o.goal - o.position))
        self._stops[i] = 0
        self._ended[i] = False
        return vec, {"seed": seed, "safety_state": o.safety_state}

    def reset(self, seed=None, options=None):
        base = 0 if seed is None else seed
        obs, infos = [], []
        for i in range(self.num_envs):
            v, info = self.reset_one(i, base + i)
            obs.append(v)
            infos.append(info)
        return np.stack(obs), infos

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 4):
            raise _skystop.InputError(f"actions: expected shape ({self.num_envs}, 4), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise _skystop.InputError("actions: expected finite numbers")
        obs, dist, outcome, stops, tracking, state, phase, t, c_stop = \
            self._batch.step(np.clip(a, self._lo, self._hi), self.frame_skip)
        ended = np.array(self._ended)
        rew = np.where(ended, 0.0, self._dist - dist)
        done = outcome > 0
        rew += np.where(done & ~ended, _BONUS[outcome], 0.0)
        term = done & (outcome != 3)
        trunc = outcome == 3
        self._dist = dist
        infos = []
        # Plain lists: indexing them is a tenth of the cost of numpy scalars.
        tl, sl, pl, tr, cl, st, dl, ol = (t.tolist(), state.tolist(), phase.tolist(), tracking.tolist(),
                                          c_stop.tolist(), stops.tolist(), done.tolist(), outcome.tolist())
        for i in range(self.num_envs):
            info = {"t": tl[i], "safety_state": _STATES[sl[i]], "phase": _PHASES[pl[i]],
                    "intervened": bool(tr[i]), "c_stop_min": cl[i],
                    "stops_issued": st[i], "stop_issued": st[i] > self._stops[i]}
            if info["stop_issued"]:
                info["stop"] = self._batch.last_stop(i)
            if sl[i] == 2:
                info["refusal"] = self._batch.refusal(i)
            if dl[i]:
                info["outcome"] = _OUTCOMES[ol[i]]
                self._ended[i] = True
            self._stops[i] = st[i]
            infos.append(info)
        return obs, rew, term, trunc, infos

    def summary(self, i):
        """The `run --json` dict of env i's flight so far."""
        return self._batch.summary(i)

    def close(self):
        self._batch = None


class Env(_EnvBase):
    """One quadrotor, one arena, the safety net as a shield (Gymnasium's API, without it).

    Env(world="forest", safety="on", frame_skip=5, max_time=None, overrides=None, faults=None)

    reset(seed=None, options=None) -> (obs, info); step(action) -> (obs, reward, terminated,
    truncated, info). action: the stick (forward, left, up, yaw_rate_deg), clipped to full stick
    (action_space); one step flies frame_skip control steps (0.004 s each). obs: OBS_NAMES.
    reward: metres closed on the goal, +10 on success, -10 on a collision, -5 out of bounds.
    terminated: success, collision or out of bounds; truncated: the time limit. info: t,
    safety_state, phase, intervened (the supervisor flew its stop or hold, not the action),
    stop_issued and stop (its speed, distance, angle, C_stop, kind and trigger), refusal (held:
    why the hand-back rule refused the action), c_stop_min, outcome at the end. `safety` is
    off | on | brake | limiter. Seeds: reset(seed=s) flies seed s (the world too, for a forest);
    reset() without one takes the next seed after the last.
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, world="forest", safety="on", frame_skip=5, max_time=None, overrides=None,
                 faults=None):
        self._v = VectorEnv(1, world, safety, frame_skip, max_time, overrides, faults, threads=1)
        self.action_space = self._v.single_action_space
        self.observation_space = self._v.single_observation_space
        self.safety = safety
        self.frame_skip = frame_skip
        self._seed = None

    def reset(self, seed=None, options=None):
        if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool) or seed < 0):
            raise _skystop.InputError(f"seed: expected a non-negative integer, got {seed!r}")
        self._seed = seed if seed is not None else (0 if self._seed is None else self._seed + 1)
        obs, info = self._v.reset_one(0, self._seed)
        return obs, info

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(1, -1)
        if a.shape != (1, 4):
            raise _skystop.InputError(f"action: expected 4 numbers, got shape {np.shape(action)}")
        obs, rew, term, trunc, infos = self._v.step(a)
        return obs[0], float(rew[0]), bool(term[0]), bool(trunc[0]), infos[0]

    def summary(self):
        """The `run --json` dict of the episode so far."""
        return self._v.summary(0)

    def render(self):
        return None

    def close(self):
        self._v.close()
