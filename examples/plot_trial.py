"""Flies one forest trial with the safety net on and plots it top-down with its stops.

    PYTHONPATH=build/python /usr/bin/python3 examples/plot_trial.py runs/forest.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import skystop  # noqa: E402


def main(out="forest.png", seed=3):
    t = skystop.Trial("forest", pilot="operator", safety="on", seed=seed)
    while not t.done:
        t.step(1000)
    s, tr = t.summary(), t.trajectory()
    obs = t.occupied_within(tr["position"][-1], 100.0)
    trunks = obs[obs[:, 2] > 0.5]
    fig, ax = plt.subplots(figsize=(10, 5))
    ax.scatter(trunks[:, 0], trunks[:, 1], s=1, c="0.6", label="observed (z > 0.5 m)")
    ax.plot(tr["position"][:, 0], tr["position"][:, 1], lw=1.2, label="flight")
    for k, st in enumerate(s["stops"]):
        i = min(range(len(tr["t"])), key=lambda j: abs(tr["t"][j] - st["t"]))
        ax.annotate(chr(65 + k % 26), tr["position"][i, :2], color="red")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"forest seed {seed}: {s['outcome']}, {s['stops_issued']} stops, "
                 f"{s['mean_speed_mps']:.2f} m/s mean")
    ax.legend(loc="upper left")
    fig.savefig(out, dpi=100, bbox_inches="tight")
    return s


if __name__ == "__main__":
    main(*(sys.argv[1:2] or []))
