"""OpenCL program assembly, building, binary caching and kernel launch.

Kernel sources live in ``kernels/`` (see :data:`KERNELS_DIR`). Programs are
assembled into one self-contained source string: ``#include "x/y.h"`` lines are
inlined recursively (each file at most once) with ``#line`` markers, so compiler
diagnostics name the real file and line (``geometry/bvh.h:88``) and so the
source string -- and hence the cache key -- changes whenever any header does.

Compiled binaries are cached on disk under ``$MLTCL_CACHE_DIR`` (default
``~/.cache/mltcl/kernels``), keyed by sha256 of source + options + device name,
device version, driver version and pyopencl version. PoCL accepts its own
binaries (``poclbin``), so the cache works on the CPU device too; if a binary is
ever rejected we silently rebuild from source and overwrite the cache entry.
Processes sharing a cache build each entry once: a build from source holds an
exclusive lock on ``<key>.lock`` beside the entry (POSIX ``flock``; no lock where
``fcntl`` is missing), and a process that waited on it reads the binary written.
"""
from __future__ import annotations

import hashlib
import logging
import os
import re
import contextlib
import tempfile
import threading
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pyopencl as cl

from mltcl.device import nogil
from mltcl.device.paths import KERNELS_DIR, find_kernels_dir, kernels_dir  # noqa: F401
from mltcl.errors import DeviceMemoryError, KernelBuildError

log = logging.getLogger("mltcl.device")

BASE_OPTIONS = "-cl-std=CL1.2"
GENERATED_NAME = "<generated>"


# --------------------------------------------------------------------------- assembly

# kernels-relative header name -> function giving its text: headers generated from host
# declarations when a program is assembled (not files; e.g. scene/bsdf_dispatch.h, from
# the BSDF declarations in mltcl/scene/bsdfs/)
_GENERATED_INCLUDES: dict = {}


def generated_include(rel: str, text_of) -> None:
    """Let ``#include "rel"`` insert ``text_of()`` (called at every assembly)."""
    _GENERATED_INCLUDES[rel] = text_of


_INCLUDE_RE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
_PRAGMA_ONCE_RE = re.compile(r"^\s*#\s*pragma\s+once\b")
#: a file holding this line is inlined at every include, not once (a template such as
#: kernels/mlt/engine.h, which makes one kernel per plug-in that includes it)
_PRAGMA_EACH_RE = re.compile(r"^\s*#\s*pragma\s+mltcl_each_include\b")


def _each_include(path: Path) -> bool:
    return any(_PRAGMA_EACH_RE.match(line) for line in path.read_text(encoding="utf-8").splitlines())


def _rel_name(path: Path, root: Path) -> str:
    try:
        return path.relative_to(root).as_posix()
    except ValueError:
        return path.as_posix()


def assemble(entry_files: Sequence[str] | str, prefix: str = "",
             root: str | os.PathLike | None = None) -> str:
    """One source string from ``entry_files`` (relative to the kernels dir).

    ``#include "rel/path.h"`` is resolved relative to the kernels dir (falling back
    to the including file's folder), inlined once (at every include if the file holds
    ``#pragma mltcl_each_include``), and surrounded by ``#line`` markers. ``#include <...>``
    is left alone. ``prefix`` comes first, as ``<generated>``.
    """
    if isinstance(entry_files, (str, os.PathLike)):
        entry_files = [entry_files]
    base = Path(root).resolve() if root is not None else kernels_dir()
    seen: set[Path] = set()
    out: list[str] = []

    if prefix:
        out.append(f'#line 1 "{GENERATED_NAME}"\n')
        out.append(prefix if prefix.endswith("\n") else prefix + "\n")

    def emit(path, text: str | None = None) -> None:
        """Inline file ``path``, or the generated header named ``path`` with ``text``."""
        name = path if text is not None else _rel_name(path, base)
        including = base / path if text is not None else path
        if text is None:
            text = path.read_text(encoding="utf-8")
        out.append(f'#line 1 "{name}"\n')
        lines = text.splitlines()
        for lineno, line in enumerate(lines, start=1):
            m = _INCLUDE_RE.match(line)
            if m is None:
                out.append("\n" if _PRAGMA_ONCE_RE.match(line) or _PRAGMA_EACH_RE.match(line) else line + "\n")
                continue
            rel = m.group(1)
            if rel in _GENERATED_INCLUDES:
                if rel not in seen:
                    seen.add(rel)
                    emit(rel, _GENERATED_INCLUDES[rel]())
                    out.append(f'#line {lineno + 1} "{name}"\n')
                else:
                    out.append("\n")
                continue
            target = _resolve_include(rel, including, base)
            if target is None:
                raise KernelBuildError(
                    f'{name}:{lineno}: included file "{m.group(1)}" not found '
                    f"(searched {base} and {including.parent})")
            if target in seen and not _each_include(target):
                out.append("\n")  # keep line numbering
                continue
            seen.add(target)
            emit(target)
            out.append(f'#line {lineno + 1} "{name}"\n')

    for entry in entry_files:
        p = Path(entry)
        path = (p if p.is_absolute() else base / p).resolve()
        if not path.is_file():
            raise KernelBuildError(f"kernel entry file not found: {entry} (in {base})")
        if path in seen:
            continue
        seen.add(path)
        emit(path)
    return "".join(out)


def _resolve_include(rel: str, including: Path, base: Path) -> Path | None:
    for cand in (base / rel, including.parent / rel):
        if cand.is_file():
            return cand.resolve()
    return None


# --------------------------------------------------------------------------- options

_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _define_value(v: Any) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if not np.isfinite(f):
            raise KernelBuildError(f"define value must be finite, got {f!r}")
        return repr(f) + "f"
    return str(v)


def make_options(defines: Mapping[str, Any] | None = None) -> str:
    """``-cl-std=CL1.2 -D A=1 -D B=2`` (sorted by name; never fast-relaxed-math)."""
    parts = [BASE_OPTIONS]
    for name in sorted(defines or {}):
        if not _NAME_RE.match(name):
            raise KernelBuildError(f"invalid define name {name!r}")
        value = (defines or {})[name]
        if value is None:
            parts.append(f"-D {name}")
            continue
        sval = _define_value(value)
        if not sval or any(c.isspace() for c in sval) or '"' in sval:
            raise KernelBuildError(
                f"define {name}={sval!r}: values must be non-empty and contain no "
                "whitespace or quotes (put complex code in the prefix instead)")
        parts.append(f"-D {name}={sval}")
    return " ".join(parts)


# --------------------------------------------------------------------------- device options

#: the define that makes kernels/common/portable.h keep OpenCL's scalar builtins (sqrt, fabs,
#: fmax, ...) instead of Clang's inline __builtin_* forms, which lower to LLVM intrinsics
#: (llvm.sqrt.f32, ...) that some devices' back ends cannot call: Oclgrind's interpreter
#: ("Undefined external function: llvm.sqrt.f32" at clCreateKernel)
OPENCL_BUILTINS_DEFINE = "MLT_OPENCL_BUILTINS"
#: a kernel calling each of portable.h's inline builtins
_BUILTINS_PROBE = (
    "__kernel void mltcl_builtins_probe(__global float* a) {"
    " float x = a[0], y = a[1];"
    " a[0] = __builtin_sqrtf(__builtin_fabsf(x)) + __builtin_fmaxf(x, y) + __builtin_fminf(x, y)"
    " + __builtin_copysignf(x, y) + (float)__builtin_isfinite(y); }")
#: (platform, device, version, driver) -> whether the device needs OPENCL_BUILTINS_DEFINE
_needs_builtins: dict[tuple, bool] = {}


def _platform_name(dev: "cl.Device") -> str:
    return dev.platform.name.strip().lower()


def needs_opencl_builtins(device: Any) -> bool:
    """Whether ``device`` cannot run Clang's inline scalar builtins. PoCL runs them (no
    probe, no change to its options); Oclgrind cannot (known by its platform name, so its
    fatal-error message is not printed for a probe); any other device is asked once per
    process by building and creating _BUILTINS_PROBE in its context."""
    dev = _cl_device(device)
    plat = _platform_name(dev)
    if "portable computing language" in plat:
        return False
    if "oclgrind" in plat:
        return True
    key = (plat, dev.name, dev.version, dev.driver_version)
    if key not in _needs_builtins:
        ctx = getattr(device, "ctx", None) or cl.Context([dev])
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", cl.CompilerWarning)
                prg = cl.Program(ctx, _BUILTINS_PROBE).build(options=BASE_OPTIONS, devices=[dev])
            cl.Kernel(prg, "mltcl_builtins_probe")
            _needs_builtins[key] = False
        except (cl.LogicError, cl.RuntimeError, cl.Error):
            _needs_builtins[key] = True
    return _needs_builtins[key]


def device_options(options: str, device: Any) -> str:
    """``options`` as built for ``device``: with ``-D MLT_OPENCL_BUILTINS`` where the device
    needs OpenCL's own builtins (needs_opencl_builtins), else unchanged."""
    if needs_opencl_builtins(device) and OPENCL_BUILTINS_DEFINE not in options.split():
        return f"{options} -D {OPENCL_BUILTINS_DEFINE}"
    return options


# --------------------------------------------------------------------------- cache

def cache_dir() -> Path:
    env = os.environ.get("MLTCL_CACHE_DIR")
    if env:
        return Path(env).expanduser()
    return Path.home() / ".cache" / "mltcl" / "kernels"


def cache_key(source: str, options: str, cl_device: "cl.Device") -> str:
    h = hashlib.sha256()
    for part in (source, options, cl_device.name, cl_device.version,
                 cl_device.driver_version, cl.VERSION_TEXT):
        h.update(part.encode("utf-8", "surrogateescape"))
        h.update(b"\0")
    return h.hexdigest()


def program_key(device: Any, source: str, options: str) -> str:
    """The kernel cache key of ``source`` built with ``options`` (as make_options gives them)
    on ``device``: cache_key of the options as built for it (device_options)."""
    return cache_key(source, device_options(options, device), _cl_device(device))


#: the suffix of a kernel cache entry holding a program binary, and of one holding a stamp
#: (see keeps_own_builds)
BINARY_SUFFIX, STAMP_SUFFIX = ".bin", ".pocl"


def keeps_own_builds(device: Any) -> bool:
    """Whether ``device``'s driver keeps its own builds: PoCL (its kernel cache, unless
    $POCL_KERNEL_CACHE is 0). Its kernel cache entries are then stamps: a build from the
    same source is served from PoCL's cache (0.1 s for path.cl), where reading the program
    binary for mltcl's cache costs PoCL a compile of every kernel's generic work-group
    function (1.6-2.4 s for path.cl on a 2-core CPU, which a cold start's first launch
    waited for)."""
    return ("portable computing language" in _platform_name(_cl_device(device))
            and os.environ.get("POCL_KERNEL_CACHE", "").strip() != "0")


def entry_path(device: Any, key: str) -> Path:
    """The kernel cache entry of the program ``key`` on ``device``: ``<key>.bin``, the
    program binary, or ``<key>.pocl``, a stamp saying the driver's own cache holds the
    build (keeps_own_builds)."""
    return cache_dir() / (key + (STAMP_SUFFIX if keeps_own_builds(device) else BINARY_SUFFIX))


def is_cached(device: Any, source: str, options: str) -> bool:
    """Whether the kernel cache has an entry for ``source`` built with ``options`` (as
    make_options gives them) on ``device``."""
    if os.environ.get("MLTCL_NO_CACHE"):
        return False
    return entry_path(device, program_key(device, source, options)).is_file()


@dataclass
class BuildInfo:
    key: str
    options: str
    cache_hit: bool
    seconds: float
    log: str
    cache_path: Path | None


def _device_description(device: Any) -> str:
    desc = getattr(device, "description", None)
    if desc:
        return desc
    d = _cl_device(device)
    return f"{d.name} ({d.platform.name}, {d.version}, {d.driver_version})"


def _cl_device(device: Any) -> "cl.Device":
    return getattr(device, "cl_device", device)


def _build_log(prg: Any, dev: "cl.Device") -> str:
    try:
        text = prg.get_build_info(dev, cl.program_build_info.LOG)
    except Exception:  # noqa: BLE001 - log retrieval is best effort
        return ""
    return (text or "").strip()


def _write_atomic(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _save_failed_source(source: str) -> str:
    fd, path = tempfile.mkstemp(prefix="mltcl-kernel-", suffix=".cl")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(source)
    return path


#: per thread: None, or the (program, cache path, build lock) triples whose cache writes
#: run_prebuilds makes after its warm-up launches (holding the entry's lock till then)
_cache_writes = threading.local()


def _write_cache(prg: "cl.Program", path: Path) -> None:
    """``prg``'s binary into the kernel cache file ``path`` (PoCL compiles a work-group
    function of every kernel for it: seconds for a large program, GIL released), or the
    stamp where ``path`` is one (entry_path)."""
    try:
        if path.suffix == STAMP_SUFFIX:
            platform = prg.get_info(cl.program_info.DEVICES)[0].platform
            _write_atomic(path, f"{platform.name.strip()} {platform.version.strip()}\n".encode("utf-8", "replace"))
            return
        binary = nogil.program_binary(prg)
        if binary:
            _write_atomic(path, binary)
    except Exception as e:  # noqa: BLE001 - the cache is optional
        log.debug("could not write kernel cache %s: %s", path, e)


@contextlib.contextmanager
def _compiler_output_ignored():
    """pyopencl's CompilerWarning ignored, in the main thread (catch_warnings swaps
    process-wide state, so another thread leaves the filters as they are)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cl.CompilerWarning)
        yield


class _BuildLock:
    """An exclusive lock on the cache entry ``path`` (``<key>.lock``) while it is built;
    without a cache path, ``fcntl`` or a writable cache folder: no lock. Held from
    :meth:`acquire` to :meth:`release` (the second a no-op), which may come from the thread
    that writes the entry's binary later (run_prebuilds)."""

    def __init__(self, path: Path | None):
        self._f = None
        self.kept = False          # released by run_prebuilds after its cache write
        if path is not None:
            try:
                import fcntl
                path.parent.mkdir(parents=True, exist_ok=True)
                self._f = open(path.with_suffix(".lock"), "a+b")
                self._fcntl = fcntl
            except (ImportError, OSError) as e:
                log.debug("no build lock for %s: %s", path, e)

    def acquire(self) -> "_BuildLock":
        if self._f is not None:
            self._fcntl.flock(self._f.fileno(), self._fcntl.LOCK_EX)
        return self

    def release(self) -> None:
        f, self._f = self._f, None
        if f is not None:
            try:
                self._fcntl.flock(f.fileno(), self._fcntl.LOCK_UN)
            finally:
                f.close()


def _load_cached(ctx: Any, dev: "cl.Device", path: Path | None, options: str, source: str):
    """The program built from the cached binary at ``path`` (from ``source`` where the
    entry is a stamp: the driver's cache serves it), or None (no entry, or one the device
    rejects)."""
    if path is None or not path.is_file():
        return None
    try:
        with _compiler_output_ignored():
            if path.suffix == STAMP_SUFFIX:
                return cl.Program(ctx, source).build(options=options, devices=[dev])
            binary = path.read_bytes()
            return cl.Program(ctx, [dev], [binary]).build(options=options, devices=[dev])
    except Exception as e:  # noqa: BLE001 - any failure: rebuild from source
        log.debug("cached binary %s rejected (%s); rebuilding from source", path, e)
        return None


def _build_from_source(device: Any, ctx: Any, dev: "cl.Device", source: str, options: str,
                       path: Path | None, lock: _BuildLock) -> cl.Program:
    """Build ``source``; its binary goes to the cache entry ``path`` (if any): now, or
    after run_prebuilds' warm-up launches when it is the one building, which then also
    releases the entry's build ``lock`` (else the caller does)."""
    prg = cl.Program(ctx, source)
    try:
        with _compiler_output_ignored():
            prg.build(options=options, devices=[dev])
    except cl.RuntimeError as e:
        compiler_log = _build_log(prg, dev) or str(e)
        saved = _save_failed_source(source)
        raise KernelBuildError(
            "OpenCL program failed to build\n"
            f"  device:  {_device_description(device)}\n"
            f"  options: {options}\n"
            f"  source:  {saved}\n"
            f"compiler log:\n{compiler_log}") from None
    if path is not None:
        pending = getattr(_cache_writes, "pending", None)
        if pending is not None and path.suffix != STAMP_SUFFIX:   # run_prebuilds writes it after its warm-ups
            pending.append((prg, path, lock))
            lock.kept = True
        else:
            _write_cache(prg, path)
    return prg


def build_source(device: Any, source: str, options: str, use_cache: bool = True) -> cl.Program:
    """Build ``source`` for ``device`` (an mltcl Device, or needs ``ctx``+``cl_device``).

    The returned program carries ``mltcl_cache_hit``, ``mltcl_build_time``,
    ``mltcl_build_log`` and ``mltcl_build_info`` (a :class:`BuildInfo`).
    """
    ctx = device.ctx
    dev = _cl_device(device)
    key = program_key(device, source, options)
    options = device_options(options, device)
    path = entry_path(device, key) if use_cache and not os.environ.get("MLTCL_NO_CACHE") else None
    t0 = time.perf_counter()
    _wait_for(key)   # a background build of the same program for another Device: then from the cache

    prg = _load_cached(ctx, dev, path, options, source)
    hit = prg is not None
    if prg is None:
        lock = _BuildLock(path).acquire()
        try:
            # another process may have built the entry while this one waited for the lock
            prg = _load_cached(ctx, dev, path, options, source)
            hit = prg is not None
            if prg is None:
                prg = _build_from_source(device, ctx, dev, source, options, path, lock)
        finally:
            if not lock.kept:
                lock.release()

    seconds = time.perf_counter() - t0
    info = BuildInfo(key=key, options=options, cache_hit=hit, seconds=seconds,
                     log=_build_log(prg, dev), cache_path=path)
    prg.mltcl_cache_hit = hit
    prg.mltcl_build_time = seconds
    prg.mltcl_build_log = info.log
    prg.mltcl_build_info = info
    log.info("built program %s… in %.3fs (%s)", key[:12], seconds,
             "cache hit" if hit else "source build")
    if info.log:
        log.debug("build log:\n%s", info.log)
    return prg


def build(device: Any, entry_files: Sequence[str] | str, defines: Mapping[str, Any] | None = None,
          prefix: str = "") -> cl.Program:
    """Assemble ``entry_files`` (+ ``prefix``) and build them with ``defines``."""
    return build_source(device, assemble(entry_files, prefix), make_options(defines))


#: cache key -> (thread, Event set when it is done) of the builds prebuild() runs
_in_flight: dict = {}


def prebuild(device: Any, programs: Sequence[tuple]) -> threading.Thread:
    """Build ``programs`` ((entry_files, defines, launches) triples) on ``device`` (an
    mltcl Device) one after the other in a background thread, so that their binaries are
    in the device's programs and in mltcl's kernel cache when the render asks for them; a
    :func:`build_source` of one of them meanwhile waits for it instead of compiling it a
    second time. ``launches``: (kernel declaration, items, local size) triples, each then
    given a :func:`warm_launch`. A failure is left for the render's own build or launch to
    report."""
    thread = threading.Thread(target=lambda: run_prebuilds(device, jobs), name="mltcl-prebuild", daemon=True)
    jobs = claim_prebuilds(device, programs, thread)
    thread.start()
    return thread


def _wait_for(key: str) -> bool:
    """Wait for another thread's prebuild of the program ``key``; whether there was one."""
    ahead = _in_flight.get(key)
    if ahead is None or ahead[0] is threading.current_thread():
        return False
    ahead[1].wait()
    return True


def wait_for_prebuild(device: Any, source: str, options: str) -> bool:
    """Wait for a prebuild of ``source`` with ``options`` on ``device`` running in another
    thread; whether there was one (its program is then in the Device's programs)."""
    if not _in_flight:
        return False
    return _wait_for(program_key(device, source, options))


def claim_prebuilds(device: Any, programs: Sequence[tuple], owner: threading.Thread) -> list:
    """:func:`prebuild`'s jobs for :func:`run_prebuilds` in thread ``owner``: from now on
    a build of one of ``programs`` in another thread waits for it."""
    jobs = []
    for entry_files, defines, launches in programs:
        key = program_key(device, assemble(entry_files), make_options(defines))
        _in_flight.setdefault(key, (owner, threading.Event()))
        jobs.append((entry_files, defines, launches, key))
    return jobs


def run_prebuilds(device: Any, jobs: list, stop: threading.Event | None = None) -> None:
    """Build (and warm up) the programs of :func:`claim_prebuilds`' ``jobs``, in order;
    their binaries go into the kernel cache after that (a binary costs PoCL a compile of
    every kernel in the program, which the render's first launch does not wait for).
    Once ``stop`` is set, what has not started is skipped (a binary left out of the cache
    is written by a later run's build)."""
    stop = stop if stop is not None else threading.Event()
    _cache_writes.pending = []
    try:
        _build_and_warm(device, jobs, stop)
    finally:
        pending, _cache_writes.pending = _cache_writes.pending, None
        for prg, path, lock in pending:
            try:
                if not stop.is_set():
                    _write_cache(prg, path)
            finally:
                lock.release()
        for *_, key in jobs:             # jobs skipped after a stop
            _in_flight.pop(key, (None, threading.Event()))[1].set()


def _build_and_warm(device, jobs, stop) -> None:
    for entry_files, defines, launches, key in jobs:
        if stop.is_set():
            return
        try:
            prg = device.build(entry_files, defines)
        except Exception as e:  # noqa: BLE001 - the render's own build reports it
            log.debug("prebuild of %s failed: %s", entry_files, e)
            continue
        finally:
            _in_flight.pop(key, (None, threading.Event()))[1].set()
        for kernel, n_items, local_size in launches:
            try:
                warm_launch(device, prg, kernel, n_items, local_size)
            except Exception as e:  # noqa: BLE001 - the render's own launch reports it
                log.debug("warm-up launch of %s failed: %s", kernel.name, e)


#: bytes of the buffer warm_launch() passes for every buffer argument (a Camera fits)
WARM_BUFFER_BYTES = 4096


def _flat_args(kernel) -> list:
    """The Args of ``kernel``, nested groups expanded (kernel_args flat); a kernel with a
    program slot cannot be warmed up."""
    try:
        return [a for _, a in kernel.flat()]
    except KeyError:
        raise KernelBuildError(f"{kernel.name}: a program slot cannot be warmed up") from None


def warm_launch(device: Any, program: "cl.Program", kernel, n_items: int, local_size="auto") -> None:
    """Launch ``kernel`` (an mltcl.device.kernel_args.Kernel of ``program``) over ``n_items``
    work-items (``local_size`` as :func:`launch` takes it) with every buffer argument a zeroed buffer and every scalar 0, on a queue of
    its own, and wait for it. PoCL compiles a kernel's work-group function at its first
    launch of each shape (local size; grid under 65536 items or not): warmed up with the
    render's shape, the render's first launch finds it compiled. Only for kernels whose
    work-items return at once when the sizes they read are 0."""
    dummy = device.buffer(np.zeros(WARM_BUFFER_BYTES, np.uint8), writable=True)
    values = [dummy if a.buffer else a.value((0.0,) * 4 if a.ctype == "float4" else 0, "warm-up launch")
              for a in _flat_args(kernel)]
    queue = cl.CommandQueue(device.ctx, _cl_device(device))
    launch(queue, cl.Kernel(program, kernel.name), n_items, *values, local_size=local_size).wait()
    dummy.release()


# --------------------------------------------------------------------------- launch

_MEMORY_CODES = {cl.status_code.OUT_OF_RESOURCES, cl.status_code.MEM_OBJECT_ALLOCATION_FAILURE,
                 cl.status_code.OUT_OF_HOST_MEMORY}


def is_memory_error(e: BaseException) -> bool:
    if isinstance(e, cl.MemoryError):
        return True
    code = getattr(e, "code", None)
    if code is None and e.args and hasattr(e.args[0], "code"):
        code = e.args[0].code()
    if callable(code):
        code = code()
    return code in _MEMORY_CODES


def work_group_size(kernel: "cl.Kernel", dev: "cl.Device") -> int | None:
    try:
        wg = int(kernel.get_work_group_info(cl.kernel_work_group_info.WORK_GROUP_SIZE, dev))
    except Exception:  # noqa: BLE001
        return None
    if wg <= 0:
        return None
    # prefer a power of two no larger than 256 (warp/wavefront friendly)
    p = 1
    while p * 2 <= min(wg, 256):
        p *= 2
    return p


def launch(queue: "cl.CommandQueue", kernel: "cl.Kernel", global_size: int, *args: Any,
           local_size: int | None | str = "auto", wait_for=None) -> "cl.Event":
    """Enqueue a 1-D ``kernel`` over ``global_size`` items.

    The global size is padded up to a multiple of the work-group size, so kernels
    must guard with ``if (gid >= n) return;``. ``local_size="auto"`` picks one from
    the kernel's WORK_GROUP_SIZE; ``None`` lets the driver choose (no padding).
    """
    n = int(global_size)
    if n <= 0:
        return cl.enqueue_marker(queue, wait_for=wait_for)
    if local_size == "auto":
        local_size = work_group_size(kernel, queue.device)
    if local_size is None:
        gsize, lsize = (n,), None
    else:
        ls = int(local_size)
        gsize, lsize = (((n + ls - 1) // ls) * ls,), (ls,)
    try:
        if args:
            kernel.set_args(*args)
        return nogil.enqueue_nd_range_kernel(queue, kernel, gsize, lsize, wait_for=wait_for)
    except (cl.MemoryError, cl.RuntimeError, cl.LogicError) as e:
        if is_memory_error(e):
            raise DeviceMemoryError(
                f"device ran out of resources launching kernel "
                f"{getattr(kernel, 'function_name', '?')} over {n} items: {e}") from None
        raise
