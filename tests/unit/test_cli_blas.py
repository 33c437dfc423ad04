"""The ``mltcl`` command runs numpy's OpenBLAS in one thread (mltcl.cli.blas_in_one_thread):
its only matrix products are small vertex transforms, whose worker threads would spin beside
PoCL's; $OPENBLAS_NUM_THREADS still decides where set."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

THREADS = """
import ctypes, sys
import numpy as np
import mltcl.cli as cli
libs = set()
with open("/proc/self/maps") as fh:
    libs = {ln.split(None, 5)[5].strip() for ln in fh if "openblas" in ln.lower() and ln.count(" ") >= 5}
getters = [getattr(ctypes.CDLL(p), n) for p in sorted(libs) for n in
           ("scipy_openblas_get_num_threads64_", "openblas_get_num_threads64_", "openblas_get_num_threads")
           if hasattr(ctypes.CDLL(p), n)]
if not getters:
    print("none")
    sys.exit(0)
before = getters[0]()
cli.blas_in_one_thread()
print(before, getters[0]())
"""


def _threads(env_extra):
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    env.update(env_extra, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", THREADS], check=True, env=env, cwd=ROOT,
                         capture_output=True, text=True).stdout.split()
    if out == ["none"]:
        pytest.skip("numpy's BLAS is not an OpenBLAS with a thread-count getter")
    return [int(x) for x in out]


def test_openblas_runs_in_one_thread():
    before, after = _threads({})
    if before == 1:
        pytest.skip("OpenBLAS starts with one thread here (one core)")
    assert after == 1


def test_openblas_num_threads_set_is_kept():
    before, after = _threads({"OPENBLAS_NUM_THREADS": "2"})
    assert before == after == 2
