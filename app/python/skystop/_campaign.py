"""skystop.experiment(): the CLI's paired campaign, here or on a cluster's workers.

It runs the very `skystop experiment` and `skystop report` the command line runs (the same
directory, byte for byte but plan_time_us): without a client in this process's machine, with
a dask.distributed Client as shards (`--shard I/N`) on the cluster's workers, merged here by
`skystop report`. A worker lost mid-campaign costs only its shard, which the scheduler flies
again elsewhere: every attempt writes a directory of its own.
"""

import os
import shutil
import signal
import subprocess
import uuid

from . import _skystop


def _binary():
    return os.environ.get("SKYSTOP_BINARY", getattr(_skystop, "_binary", "skystop"))


def _die_with_parent():  # pragma: no cover - runs in the child
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except Exception:
        pass


def _cli(args, what):
    """Runs `skystop ARGS`; InputError with the CLI's message on exit 2."""
    r = subprocess.run([_binary()] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, preexec_fn=_die_with_parent)
    if r.returncode == 2:
        msg = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "bad input"
        for prefix in ("skystop experiment: ", "skystop report: ", "skystop: "):
            if msg.startswith(prefix):
                msg = msg[len(prefix):]
                break
        raise _skystop.InputError(msg)
    if r.returncode != 0:
        raise RuntimeError(f"skystop {what} exited {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def _names(x, what):
    if isinstance(x, str):
        return x
    try:
        items = list(x)
    except TypeError:
        raise _skystop.InputError(f"{what}: expected a name or a sequence of names, got {x!r}") from None
    if not items or not all(isinstance(i, str) for i in items):
        raise _skystop.InputError(f"{what}: expected a non-empty sequence of names, got {x!r}")
    return ",".join(items)


def _pairs(mapping, what):
    if mapping is None:
        return []
    if not isinstance(mapping, dict):
        raise _skystop.InputError(f"{what}: expected a dict of \"NAME\": value, got {mapping!r}")
    out = []
    for k, v in mapping.items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        elif isinstance(v, (list, tuple)):
            v = "[" + ", ".join(str(x) for x in v) + "]"
        out.append(f"{k}={v}")
    return out


def _int(x, what, lo, hi):
    if not isinstance(x, int) or isinstance(x, bool) or not lo <= x <= hi:
        raise _skystop.InputError(f"{what}: expected an integer in [{lo}, {hi}], got {x!r}")
    return x


def _args(worlds, safety, trials, seed, pilot, overrides, faults, sweep):
    a = ["--worlds", _names(worlds, "worlds"), "--safety", _names(safety, "safety"),
         "--trials", str(_int(trials, "trials", 1, 100000)),
         "--seed", str(_int(seed, "seed", 0, 2 ** 63 - 1))]
    if not isinstance(pilot, str):
        raise _skystop.InputError(f"pilot: expected a built-in name or a pilot file, got {pilot!r}")
    a += ["--pilot", pilot]
    for s in _pairs(overrides, "overrides"):
        a += ["--set", s]
    for f in _pairs(faults, "faults"):
        a += ["--fault", f]
    if sweep is not None:
        if not isinstance(sweep, dict):
            raise _skystop.InputError(f"sweep: expected a dict of \"SECTION.KEY\": [values], got {sweep!r}")
        for k, vs in sweep.items():
            vs = vs if isinstance(vs, (list, tuple)) else [vs]
            a += ["--sweep", f"{k}=" + ",".join(str(v) for v in vs)]
    return a


def _fly_shard(binary, args, index, count, parts):
    """One shard on a worker: its own directory per attempt (a lost worker's is left)."""
    os.environ["SKYSTOP_BINARY"] = binary
    part = os.path.join(parts, f"part-{index:04d}-{uuid.uuid4().hex[:8]}")
    _cli(["experiment"] + args + ["--shard", f"{index}/{count}", "--jobs", "1", "--quiet",
                                  "--out", part], "experiment")
    return part


def experiment(out, worlds=("forest", "warehouse"), safety=("off", "on"), trials=10, seed=1,
               overrides=None, client=None, pilot="operator", faults=None, sweep=None,
               jobs=None, shards=None, force=False):
    """Flies a paired campaign into directory `out` and returns its path.

    The directory `skystop experiment --out` writes for the same arguments (trials.csv,
    stops.csv, report.md, plots/). worlds, safety: names or sequences of names; overrides
    and faults: {"safety.beta": 0.25} as --set / --fault; sweep: {"safety.beta": [0.2, 0.4]}
    as --sweep. With `client` (a dask.distributed.Client) the trials fly as `shards` shards
    (default: twice the workers, at most `trials`) on the cluster's workers and are merged
    here by `skystop report`; trials.csv and stops.csv are the same as without it, but
    plan_time_us. `jobs`: parallel trials without a client (default: every core).
    """
    if not isinstance(out, (str, os.PathLike)):
        raise _skystop.InputError(f"out: expected a directory path, got {out!r}")
    out = os.fspath(out)
    args = _args(worlds, safety, trials, seed, pilot, overrides, faults, sweep)
    force_arg = ["--force"] if force else []
    if client is None:
        extra = [] if jobs is None else ["--jobs", str(_int(jobs, "jobs", 1, 256))]
        _cli(["experiment"] + args + extra + force_arg + ["--quiet", "--out", out], "experiment")
        return out
    if shards is None:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        shards = min(trials, 2 * workers)
    _int(shards, "shards", 1, trials)
    parts = os.path.abspath(out) + f".parts-{uuid.uuid4().hex[:8]}"
    os.makedirs(parts)
    try:
        futures = [client.submit(_fly_shard, _binary(), args, i, shards, parts, pure=False)
                   for i in range(shards)]
        dirs = client.gather(futures)
        _cli(["report"] + dirs + force_arg + ["--out", out], "report")
    finally:
        shutil.rmtree(parts, ignore_errors=True)
    return out
