"""skystop.experiment on a real Dask cluster: a scheduler and two worker processes on loopback,
one killed mid-campaign; the merged directory equals the CLI's unsharded run."""
import csv
import os
import signal
import subprocess
import sys
import time

import pytest

import skystop
from conftest import cli

distributed = pytest.importorskip("distributed")

WALL = os.path.join(os.path.dirname(__file__), "data", "wall.yaml")
SCHEDULER = "/usr/bin/dask-scheduler"
WORKER = "/usr/bin/dask-worker"


def rows(path, drop=("plan_time_us",)):
    with open(path, newline="") as f:
        r = list(csv.reader(f))
    keep = [i for i, c in enumerate(r[0]) if c not in drop]
    return [[row[i] for i in keep] for row in r]


def start(args, log):
    env = dict(os.environ)
    return subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)


@pytest.fixture
def cluster(tmp_path):
    log = open(tmp_path / "cluster.log", "w")
    sched_file = str(tmp_path / "scheduler.json")
    procs = [start([SCHEDULER, "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                    "--scheduler-file", sched_file], log)]
    deadline = time.time() + 60
    while not os.path.exists(sched_file) and time.time() < deadline:
        time.sleep(0.2)
    assert os.path.exists(sched_file), open(tmp_path / "cluster.log").read()
    workers = []
    for i in range(2):
        w = start([WORKER, "--scheduler-file", sched_file, "--nthreads", "1", "--nworkers", "1",
                   "--no-nanny", "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{i}",
                   "--local-directory", str(tmp_path / f"w{i}")], log)
        workers.append(w)
    procs += workers
    client = distributed.Client(scheduler_file=sched_file, timeout=60)
    client.wait_for_workers(2, timeout=60)
    try:
        yield client, workers
    finally:
        client.close()
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
        log.close()


def test_dask_campaign_survives_a_lost_worker_and_equals_the_unsharded_run(cluster, tmp_path):
    client, workers = cluster
    args = dict(worlds=[WALL, "forest"], safety=("off", "on"), trials=6, seed=40,
                overrides={"safety.beta": 0.3})
    ref = tmp_path / "ref"
    code, _, err = cli("experiment", "--worlds", f"{WALL},forest", "--safety", "off,on", "--trials", "6",
                       "--seed", "40", "--set", "safety.beta=0.3", "--quiet", "--out", str(ref))
    assert code == 0, err

    # Kill one worker as soon as it holds a shard: the scheduler flies that shard again elsewhere.
    import threading

    killed = []

    def killer():
        deadline = time.time() + 120
        while time.time() < deadline:
            processing = client.processing()
            busy = [a for a, tasks in processing.items() if tasks]
            if busy:
                info = client.scheduler_info()["workers"]
                name = info[busy[0]]["name"]
                victim = workers[int(str(name)[1:])]
                time.sleep(0.5)
                os.killpg(victim.pid, signal.SIGKILL)
                killed.append(name)
                return
            time.sleep(0.05)

    k = threading.Thread(target=killer)
    k.start()
    out = skystop.experiment(str(tmp_path / "dask"), client=client, shards=6, **args)
    k.join()
    assert killed, "no worker was killed"
    for name in ("trials.csv", "stops.csv"):
        assert rows(os.path.join(out, name)) == rows(ref / name), name
    assert os.path.isfile(os.path.join(out, "report.md"))
    # Only the campaign's own directory is left beside it.
    leftovers = [p for p in os.listdir(tmp_path) if p.startswith("dask.")]
    assert leftovers == []


def test_bad_input_on_the_cluster_path_is_one_input_error(cluster, tmp_path):
    client, _ = cluster
    with pytest.raises(skystop.InputError, match="safety.bta"):
        skystop.experiment(str(tmp_path / "bad"), worlds=[WALL], trials=2, client=client,
                           overrides={"safety.bta": 1})
