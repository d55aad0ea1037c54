"""import skystop: the module against the CLI (interfaces.md section 8)."""
import copy
import math
import os

import numpy as np
import pytest

import skystop
from conftest import CONTRACT, cli, cli_json, strip_clock

WALL = os.path.join(os.path.dirname(__file__), "data", "wall.yaml")
GO2 = os.path.join(os.path.dirname(__file__), "data", "go2.yaml")


def go2(obs):
    return (2.0, 0.0, 0.0, 0.0) if obs.t >= 0.5 else (0.0, 0.0, 0.0, 0.0)


# The repository's own world and pilot always; the contract's public ones too where the
# shared copy sits beside the repository (a clean clone has none).
CASES = [(WALL, GO2), (os.path.join(CONTRACT, "worlds", "box-hall.yaml"),
                       os.path.join(CONTRACT, "pilots", "straight.yaml"))]


@pytest.mark.parametrize("world,pilot", CASES, ids=["repo", "contract"])
@pytest.mark.parametrize("safety", ["off", "on"])
def test_run_equals_the_cli(safety, world, pilot):
    if not os.path.exists(world):
        pytest.skip(f"no shared contract copy at {world}")
    mine = skystop.run(world, pilot=pilot, safety=safety, seed=4)
    theirs = cli_json("run", "--world", world, "--pilot", pilot, "--safety", safety, "--seed", "4", "--json")
    assert strip_clock(mine, pilot=False) == strip_clock(theirs, pilot=False)


def test_run_equals_the_cli_with_overrides_and_faults():
    kw = dict(overrides={"safety.beta": 0.25, "vehicle.teleop.forward_speed": 2.5},
              faults={"sensor.dropout": 0.3})
    mine = skystop.run("forest", pilot="operator", safety="on", seed=3, max_time=20, **kw)
    theirs = cli_json("run", "--world", "forest", "--pilot", "operator", "--safety", "on", "--seed", "3",
                      "--max-time", "20", "--set", "safety.beta=0.25", "--set", "vehicle.teleop.forward_speed=2.5",
                      "--fault", "sensor.dropout=0.3", "--json")
    assert strip_clock(mine, pilot=False) == strip_clock(theirs, pilot=False)
    assert mine["overrides"] == {"safety.beta": 0.25, "vehicle.teleop.forward_speed": 2.5}


@pytest.mark.parametrize("safety", ["off", "on"])
def test_callable_pilot_flies_exactly_as_its_timeline(safety):
    a = skystop.Trial(WALL, pilot=go2, safety=safety, seed=2)
    b = skystop.Trial(WALL, pilot=GO2, safety=safety, seed=2)
    while not a.done:
        a.step(37)
    while not b.done:
        b.step(37)
    assert strip_clock(a.summary()) == strip_clock(b.summary())
    assert a.summary()["pilot"] == "go2"
    ta, tb = a.trajectory(), b.trajectory()
    np.testing.assert_array_equal(ta["position"], tb["position"])
    expected = "collision" if safety == "off" else "timeout"
    assert a.summary()["outcome"] == expected


class Pusher:
    """A pilot with state: pushes at the wall, counts the steps it was held."""

    def __init__(self):
        self.held = 0

    def __call__(self, obs):
        if obs.safety_state != "monitoring":
            self.held += 1
        return (1.5, 0.0, 0.0, 0.0)


def test_save_and_restore_replay_exactly_with_a_stateful_pilot():
    p = Pusher()
    t = skystop.Trial(WALL, pilot=p, safety="on", seed=5)
    t.step(1000)
    snap = t.save()
    t.step(1500)
    first, traj1 = t.summary(), t.trajectory()
    t.restore(snap)
    t.step(1500)
    second, traj2 = t.summary(), t.trajectory()
    assert strip_clock(first) == strip_clock(second)
    np.testing.assert_array_equal(traj1["position"], traj2["position"])
    assert first["stops_issued"] >= 1


def test_restore_refuses_a_state_from_another_trial():
    a = skystop.Trial(WALL, pilot=GO2, seed=1)
    b = skystop.Trial("forest", pilot="operator", seed=1)
    with pytest.raises(skystop.InputError, match="another trial"):
        b.restore(a.save())


def test_summary_so_far_and_at_the_end_equal_run():
    t = skystop.Trial(WALL, pilot=GO2, safety="on", seed=3)
    t.step(250)
    mid = t.summary()
    assert mid["time_s"] == pytest.approx(1.0) and mid["outcome"] == "timeout" and not t.done
    while not t.done:
        t.step(1000)
    assert strip_clock(t.summary()) == strip_clock(skystop.run(WALL, pilot=GO2, safety="on", seed=3))


def test_observation_holds_state_estimate_supervisor_and_plan():
    seen = []

    def pilot(obs):
        seen.append((obs.t, obs.safety_state, obs.stop_plan, obs.c_stop_min, obs.position.copy(),
                     obs.velocity.copy(), obs.estimate_velocity.copy(), obs.command_velocity.copy()))
        return go2(obs)

    t = skystop.Trial(WALL, pilot=pilot, safety="on", seed=1)
    while not t.done:
        t.step(500)
    states = {s[1] for s in seen}
    assert {"monitoring", "stopping", "holding"} <= states
    plans = [s[2] for s in seen if s[1] == "stopping"]
    assert plans and all(p is not None and p.ndim == 2 and p.shape[1] == 3 for p in plans)
    assert all(s[2] is None for s in seen if s[1] == "monitoring")
    assert any(math.isfinite(s[3]) for s in seen)
    for (t0, *_), (t1, *_) in zip(seen, seen[1:]):
        assert t1 == pytest.approx(t0 + 0.004)
    assert all(isinstance(s[4], np.ndarray) and s[4].shape == (3,) for s in seen)
    # Without state faults the safety module is given the true state (as of its step: the
    # one before the pilot's call).
    for prev, cur in zip(seen[-50:], seen[-49:]):
        np.testing.assert_array_equal(prev[5], cur[6])


def test_map_queries_answer_with_numpy():
    t = skystop.Trial(WALL, pilot=GO2, safety="on", seed=1)
    t.step(100)
    pts = t.occupied_within([5.0, 0.0, 1.5], 2.0)
    assert isinstance(pts, np.ndarray) and pts.ndim == 2 and pts.shape[1] == 3 and len(pts) > 10
    assert np.all(np.linalg.norm(pts - [5.0, 0.0, 1.5], axis=1) <= 2.0 + 1e-9)
    c = t.clearance([5.0, 0.0, 3.0], 10.0)
    assert 0.69 < c < 0.9  # the near face is 0.8 m away (the floor 3); a hit cell straddles the face
    assert t.clearance([5.0, 0.0, 3.0], 0.5) == 0.5  # nothing nearer than the cap
    assert all(t.occupancy(p) == "occupied" for p in pts[:20])
    assert t.occupancy([7.0, 0.0, 1.5]) == "unknown"  # behind the wall
    assert t.occupancy([2.0, 0.0, 1.5]) == "free"
    assert t.resolution == pytest.approx(0.1)


def test_bad_input_raises_input_error_with_the_cli_message():
    cases = [
        (dict(world="no-such-world"), ["--world", "no-such-world"]),
        (dict(world=WALL, pilot="nobody"), ["--world", WALL, "--pilot", "nobody"]),
        (dict(world=WALL, overrides={"safety.bta": 1}), ["--world", WALL, "--set", "safety.bta=1"]),
        (dict(world=WALL, overrides={"safety.beta": -1}), ["--world", WALL, "--set", "safety.beta=-1"]),
        (dict(world=WALL, faults={"sensor.dropout": 2}), ["--world", WALL, "--fault", "sensor.dropout=2"]),
        (dict(world=WALL, safety="maybe"), ["--world", WALL, "--safety", "maybe"]),
    ]
    for kwargs, args in cases:
        with pytest.raises(skystop.InputError) as e:
            skystop.run(**kwargs)
        code, _, err = cli("run", *args)
        assert code == 2
        assert isinstance(e.value, ValueError)
        # The CLI's message, without its "skystop run: " prefix (and the flag's own name).
        assert str(e.value).split(": ", 1)[-1] in err, (str(e.value), err)


@pytest.mark.parametrize("ret,match", [
    ((1, 2, 3), "four numbers"), ("abcd", "four numbers"), (None, "four numbers"),
    ((1, 2, 3, float("nan")), "finite"), ((float("inf"), 0, 0, 0), "finite"), ((True, 0, 0, 0), "four numbers"),
])
def test_a_bad_pilot_ends_the_trial_naming_the_step_and_value(ret, match):
    def pilot(obs):
        return ret if obs.t >= 0.1 else (0, 0, 0, 0)

    t = skystop.Trial(WALL, pilot=pilot, seed=1)
    with pytest.raises(skystop.PilotError, match=match) as e:
        t.step(1000)
    assert "step 25" in str(e.value) and "t = 0.1" in str(e.value)
    assert t.done and "error" in t.summary()


def test_a_raising_pilot_ends_the_trial():
    def pilot(obs):
        if obs.t > 0.2:
            raise ZeroDivisionError("boom")
        return (0, 0, 0, 0)

    with pytest.raises(skystop.PilotError, match="ZeroDivisionError: boom"):
        skystop.run(WALL, pilot=pilot)


def test_wrong_types_never_crash_the_interpreter():
    junk = [None, 1.5, -1, 2 ** 70, "x", b"bytes", [1, 2], {"a": 1}, object(), float("nan"), True]
    for j in junk:
        for call in (lambda: skystop.run(j), lambda: skystop.run(WALL, pilot=j),
                     lambda: skystop.run(WALL, safety=j), lambda: skystop.run(WALL, seed=j),
                     lambda: skystop.run(WALL, max_time=j), lambda: skystop.run(WALL, overrides=j),
                     lambda: skystop.run(WALL, faults=j), lambda: skystop.Trial(WALL).step(j),
                     lambda: skystop.Trial(WALL).restore(j), lambda: skystop.Trial(WALL).clearance(j),
                     lambda: skystop.Trial(WALL).occupied_within([0, 0, 1], j),
                     lambda: skystop.Env(world=j), lambda: skystop.Env(WALL).step(j),
                     lambda: skystop.VectorEnv(j, WALL),
                     lambda: skystop.experiment(j) if not isinstance(j, str) else None,
                     lambda: skystop.experiment("unused", trials=j, worlds=[WALL]) if not isinstance(j, int) else None):
            try:
                call()
            except (skystop.InputError, TypeError, ValueError, skystop.PilotError, RuntimeError):
                pass


def test_params_and_faults_by_their_cli_names():
    names = {p["name"]: p for p in skystop.params()}
    assert names["safety.beta"]["default"] == "0.3"
    assert "sensor.dropout" in skystop.faults()


def test_every_public_object_documents_itself():
    for name in skystop.__all__:
        obj = getattr(skystop, name)
        assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
    for cls in (skystop.Trial, skystop.Observation):
        for attr in dir(cls):
            if not attr.startswith("_"):
                assert getattr(cls, attr).__doc__, f"{cls.__name__}.{attr}"


def test_copy_of_a_plain_function_pilot_is_fine():
    t = skystop.Trial(WALL, pilot=go2, seed=1)
    t.step(10)
    copy.deepcopy(go2)
    s = t.save()
    t.step(10)
    t.restore(s)
    assert t.t == pytest.approx(0.04)
