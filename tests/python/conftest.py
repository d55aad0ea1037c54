"""Shared fixtures: the built CLI (for comparisons) and the contract's worlds and pilots."""
import json
import os
import subprocess

import pytest

import skystop

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONTRACT = os.path.join(os.path.dirname(ROOT), "shared", "contract")
DATA = os.path.join(ROOT, "tests", "python", "data")


def cli(*args):
    """Runs the skystop executable the module was built with: (exit code, stdout, stderr)."""
    r = subprocess.run([skystop._skystop._binary] + list(args), capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def cli_json(*args):
    code, out, err = cli(*args)
    assert code == 0, err
    return json.loads(out)


def strip_clock(summary, pilot=True):
    s = dict(summary)
    s["stops"] = [{k: v for k, v in st.items() if k != "plan_time_us"} for st in s["stops"]]
    if pilot:
        s.pop("pilot", None)
    return s


@pytest.fixture
def data():
    return DATA
