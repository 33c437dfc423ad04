"""Subprocess helpers for the scaling tests: a render in its own process (for signals,
SIGKILL and PoCL device configurations, which PoCL reads when it loads)."""
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "data", "scenes", "tiny.xml")
#: a constant environment over diffuse shapes: camera paths that escape carry much of every
#: length, so with mlt's boot_camera = 0.5 most chains start from camera-pool samples (16 px,
#: 256 chains: 206-213 per epoch; 24 px, 512 chains: 414-426; on tiny.xml 0-1 of 256)
CONSTANT = os.path.join(HERE, "..", "data", "scenes", "features", "constant.xml")


def constant_scene(res: int):
    """CONSTANT with a film of res x res pixels (its camera takes no res parameter)."""
    import mltcl
    sc = mltcl.load_scene(CONSTANT)
    sc.camera.width = sc.camera.height = res
    return sc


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
