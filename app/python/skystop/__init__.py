"""skystop from Python: the quadrotor teleoperation simulator and its safety net.

    import skystop
    s = skystop.run("forest", pilot="operator", safety="on", seed=3)   # the `run --json` dict
    t = skystop.Trial("warehouse", pilot=my_pilot)                      # step it yourself
    env = skystop.Env("forest", safety="on")                            # Gymnasium-style env
    skystop.experiment("runs/e", trials=10, client=dask_client)         # paired campaigns

Everything is the same engine as the `skystop` command (interfaces.md section 8; the
reference is docs/python.md). Bad input raises skystop.InputError (a ValueError) with the
message the CLI prints; a callable pilot that fails raises skystop.PilotError.
"""

from ._skystop import (InputError, Observation, PilotError, Trial, TrialState, params,  # noqa: F401
                       run, version)
from ._env import Box, Env, VectorEnv  # noqa: F401
from ._campaign import experiment  # noqa: F401

__all__ = ["run", "Trial", "Observation", "TrialState", "InputError", "PilotError", "Env",
           "VectorEnv", "Box", "experiment", "params", "faults", "version"]


def faults():
    """The names `faults=` takes (as --fault NAME=VALUE), from the parameter table."""
    return [p["name"][len("fault."):] for p in params() if p["name"].startswith("fault.")]


try:  # Gymnasium is not on Debian 12; where it is installed, the env registers itself.
    import gymnasium as _gym

    _gym.register(id="skystop/Teleop-v0", entry_point="skystop:Env")
except Exception:  # pragma: no cover - depends on the machine
    pass
