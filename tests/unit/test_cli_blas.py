"""Process settings of the ``mltcl`` command: numpy's OpenBLAS in one thread
(mltcl.cli.blas_in_one_thread: its only matrix products are small vertex transforms, whose
worker threads would spin beside PoCL's; $OPENBLAS_NUM_THREADS still decides where set),
and glibc's malloc keeping freed memory for reuse (malloc_keeps_freed_memory)."""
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


REUSE = """
import ctypes, resource, sys
import numpy as np
import mltcl.cli as cli
if sys.argv[1] == "on":
    cli.malloc_keeps_freed_memory()
elif sys.argv[1] == "direct":      # the same two mallopt calls, made here
    libc = ctypes.CDLL(None)
    libc.mallopt(cli.M_MMAP_THRESHOLD, cli.MMAP_THRESHOLD_MAX)
    libc.mallopt(cli.M_TRIM_THRESHOLD, 2 ** 31 - 1)
np._core.multiarray._set_madvise_hugepage(False)
a = np.ones(20 << 17)          # 20 MiB, touched
del a
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
b = np.ones(20 << 17)          # the same size again
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc")
def test_freed_memory_is_reused_without_page_faults():
    # glibc's default mmaps a 20 MiB array afresh (a fault per 4 KiB page); kept, the
    # memory of a freed one serves the next
    # without the variables malloc_keeps_freed_memory defers to (dask's nanny, started by
    # the cluster tests in the same pytest worker, sets MALLOC_TRIM_THRESHOLD_ in os.environ)
    env = {k: v for k, v in os.environ.items()
           if k not in ("GLIBC_TUNABLES", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_")}
    env["PYTHONPATH"] = ROOT + os.pathsep + os.environ.get("PYTHONPATH", "")

    def faults(mode):
        # the fewest of three fresh processes: a process whose heap cannot grow in place
        # (sbrk refused next to a mapping) gets that block by mmap whatever the setting
        return min(int(subprocess.run([sys.executable, "-c", REUSE, mode], check=True, env=env, cwd=ROOT,
                                      capture_output=True, text=True).stdout) for _ in range(3))

    # where this process's malloc ignores glibc's mallopt (another allocator preloaded, a
    # sandbox's memory layout: CI machines at 6742664 and a704019 saw 5121 faults both ways)
    # the command's setting cannot help, and the direct calls show it
    direct = faults("direct")
    if direct > 4000:
        pytest.skip(f"mallopt does not keep freed memory here ({direct} faults with it called directly)")
    got = {mode: faults(mode) for mode in ("off", "on")}
    assert got["off"] > 4000 and got["on"] < 500, (got, direct)
