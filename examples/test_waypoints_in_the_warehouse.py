"""A pilot written as a Python class with state: it flies the warehouse's aisles point by point
and must reach the goal, with the safety net on and off."""
import numpy as np
import pytest

import skystop

# The aisles a person would fly (worlds/warehouse.yaml's route), then the goal.
ROUTE = [(16.5, 3.0), (18.8, 4.4), (19.0, 7.4), (21.0, 8.5), (31.0, 8.5), (33.0, 9.8),
         (33.0, 17.3), (35.0, 19.0), (43.0, 19.5)]


class AislePilot:
    """Heads for the next route point at `speed`, turning its nose along the way. When the
    safety net holds it, it lets go of the sticks once (the hand-back rule asks that), then
    pushes on."""

    def __init__(self, speed=1.5, reach=0.3):
        self.speed, self.reach, self.next = speed, reach, 0
        self.released = False

    def __call__(self, obs):
        if obs.safety_state == "monitoring":
            self.released = False
        elif not self.released:
            self.released = obs.safety_state == "holding"
            return (0.0, 0.0, 0.0, 0.0)
        p = obs.position
        while self.next < len(ROUTE) - 1 and np.hypot(*(np.array(ROUTE[self.next]) - p[:2])) < self.reach:
            self.next += 1
        target = np.array([*ROUTE[self.next], 1.5])
        d = target - p
        heading = np.radians(obs.yaw_deg)
        ahead = np.arctan2(d[1], d[0]) - heading
        ahead = (ahead + np.pi) % (2 * np.pi) - np.pi
        c, s = np.cos(heading), np.sin(heading)
        fwd, left = c * d[0] + s * d[1], -s * d[0] + c * d[1]
        n = max(np.hypot(fwd, left), 1e-9)
        v = min(self.speed, n)
        return (v * fwd / n, v * left / n, 0.8 * d[2], np.degrees(1.5 * ahead))


@pytest.mark.parametrize("safety", ["on", "off"])
def test_the_aisle_pilot_reaches_the_goal(safety):
    pilot = AislePilot()
    s = skystop.run("warehouse", pilot=pilot, safety=safety, seed=1, max_time=90)
    assert s["outcome"] == "success", s
    assert pilot.next == len(ROUTE) - 1  # it flew the whole route
    assert s["min_obstacle_distance_m"] > 0.25  # the hull (0.155 m) and 0.1 m to spare


def test_assert_in_the_middle_of_a_flight():
    t = skystop.Trial("warehouse", pilot=AislePilot(), safety="on", seed=2, max_time=90)
    while not t.done:
        t.step(250)  # one second
        obs = t.obs()
        assert obs.position[2] == pytest.approx(1.5, abs=0.3), f"altitude at t = {obs.t}"
        assert t.world["bounds_min"][0] <= obs.position[0] <= t.world["bounds_max"][0]
    assert t.summary()["outcome"] == "success"
