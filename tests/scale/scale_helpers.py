"""Subprocess helpers for the scaling tests: a render in its own process (for signals,
SIGKILL and PoCL device configurations, which PoCL reads when it loads)."""
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")


def mltcl_cmd(*args):
    return [sys.executable, "-m", "mltcl", *[str(a) for a in args]]


def start(*args, env=None):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.Popen(mltcl_cmd(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e)


def wait_for(predicate, timeout_s=120.0, proc=None):
    """Poll ``predicate()`` until true (or the process ends / the time runs out)."""
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        if predicate():
            return True
        if proc is not None and proc.poll() is not None:
            return bool(predicate())
        time.sleep(0.05)
    return False
