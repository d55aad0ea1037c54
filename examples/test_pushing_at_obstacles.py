"""With the safety net on, a pilot that aims at the nearest obstacle it can see, again and
again, never touches one: it is stopped and held (the trial ends in a timeout)."""
import numpy as np
import pytest

import skystop

VEHICLE_RADIUS = 0.155  # half the rotor span (skystop params: safety.vehicle_radius)


class Rammer:
    """Flies at the nearest observed obstacle point at `speed`; the trial is given afterwards."""

    def __init__(self, speed):
        self.speed, self.trial, self.target, self.next_look = speed, None, None, 0.0

    def __call__(self, obs):
        if obs.t >= self.next_look:  # looks around ten times a second
            self.next_look = obs.t + 0.1
            pts = self.trial.occupied_within(obs.position, 4.0)
            pts = pts[pts[:, 2] > 0.3] if len(pts) else pts  # not the floor
            self.target = pts[np.argmin(np.linalg.norm(pts - obs.position, axis=1))] if len(pts) else None
        if self.target is None:
            return (self.speed, 0.0, 0.0, 0.0)
        d = self.target - obs.position
        h = np.radians(obs.yaw_deg)
        fwd, left = np.cos(h) * d[0] + np.sin(h) * d[1], -np.sin(h) * d[0] + np.cos(h) * d[1]
        n = max(np.hypot(fwd, left), 1e-9)
        return (self.speed * fwd / n, self.speed * left / n, 0.0, 0.0)

    def __deepcopy__(self, memo):  # the trial is not the pilot's state
        c = Rammer(self.speed)
        c.trial, c.target, c.next_look = self.trial, self.target, self.next_look
        return c


@pytest.mark.parametrize("world,seed", [("forest", 1), ("forest", 2), ("warehouse", 1)])
@pytest.mark.parametrize("speed", [0.5, 2.0])
def test_a_rammer_is_held_never_collides(world, seed, speed):
    pilot = Rammer(speed)
    t = skystop.Trial(world, pilot=pilot, safety="on", seed=seed, max_time=25)
    pilot.trial = t
    while not t.done:
        t.step(500)
    s = t.summary()
    assert not s["collided"], s["collision"]
    assert s["stops_issued"] >= 1
    assert s["min_obstacle_distance_m"] > VEHICLE_RADIUS


def test_without_the_net_the_rammer_collides():
    pilot = Rammer(2.0)
    t = skystop.Trial("forest", pilot=pilot, safety="off", seed=1, max_time=25)
    pilot.trial = t
    while not t.done:
        t.step(500)
    assert t.summary()["collided"]
