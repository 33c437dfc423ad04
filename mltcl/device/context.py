"""OpenCL device discovery and selection (never interactive)."""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np
import pyopencl as cl

from mltcl.errors import DeviceError, DeviceMemoryError
from mltcl.device import program as _program

NO_PLATFORM_MESSAGE = (
    "no OpenCL platform found. Install one: `pip install pocl-binary-distribution` (CPU) "
    "or your GPU vendor's OpenCL driver (e.g. `apt install pocl-opencl-icd`)")

ENV_DEVICE = "MLTCL_DEVICE"
MIB = 1024 * 1024


@dataclass(frozen=True)
class DeviceInfo:
    index: int
    platform: str
    name: str
    type: str  # 'cpu' | 'gpu' | 'accelerator' | 'other'
    version: str
    driver_version: str
    compute_units: int
    global_mem_mib: int
    max_alloc_mib: int

    @property
    def haystack(self) -> str:
        return f"{self.platform} {self.name} {self.type}".lower()


def _type_name(t: int) -> str:
    if t & cl.device_type.GPU:
        return "gpu"
    if t & cl.device_type.CPU:
        return "cpu"
    if t & cl.device_type.ACCELERATOR:
        return "accelerator"
    return "other"


def _platforms() -> list:
    try:
        plats = cl.get_platforms()
    except (cl.LogicError, cl.RuntimeError, cl.Error) as e:  # e.g. PLATFORM_NOT_FOUND_KHR
        raise DeviceError(NO_PLATFORM_MESSAGE) from e
    if not plats:
        raise DeviceError(NO_PLATFORM_MESSAGE)
    return list(plats)


#: a kernel every OpenCL C compiler must build: a device whose compiler fails on it is left
#: out (PoCL 3.0 from pip, whose LLVM 14 does not know AMD's Zen 5, targets CPU 'generic',
#: which its own clang rejects: every build fails with "unknown target CPU 'generic'")
_PROBE_SOURCE = "__kernel void mltcl_probe(__global int* a) { a[get_global_id(0)] = 1; }"
#: (platform, device, version) -> None when the probe built, else the compiler's first error
probed: dict[tuple, str | None] = {}
#: devices left out by the probe, as "platform: device: reason", for messages
UNUSABLE: list[str] = []


def compiler_fault(plat, d) -> str | None:
    """Why ``d``'s OpenCL C compiler cannot build kernels, or None. Only PoCL (a CPU
    compiler that targets the host it runs on) is probed; a vendor's GPU driver is taken
    as it is (a context per probe would cost seconds there)."""
    if "portable computing language" not in plat.name.lower():
        return None
    key = (plat.name, plat.version, d.name, d.version)
    if key not in probed:
        probed[key] = _probe_on_disk(plat, d)
    return probed[key]


def _probe_on_disk(plat, d) -> str | None:
    """compiler_fault's answer, kept in the kernel cache (``<key>.probe``: empty when the probe
    built, else the error) so that a process whose kernels come from the cache does not
    start a compiler for the probe (0.2 s with PoCL); without a cache, probe each time."""
    path = None
    if not os.environ.get("MLTCL_NO_CACHE"):
        path = _program.cache_dir() / (_program.cache_key(_PROBE_SOURCE, plat.version, d) + ".probe")
        try:
            text = path.read_text(encoding="utf-8")
            return text or None
        except (OSError, UnicodeDecodeError):
            pass
    fault, keep = _probe(d)
    if path is not None and keep:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(fault or "", encoding="utf-8")
        except OSError:
            pass
    return fault


#: the probes' contexts, kept for the process: when PoCL's last context is released it
#: drops its compiler's state, and the device's own context (made next) then started it again
#: (0.35 s of a first run's next compile)
probe_contexts: list = []


def _probe(d) -> tuple[str | None, bool]:
    """Build _PROBE_SOURCE on ``d``: (None, or the compiler's first error line; whether the
    answer is the compiler's, to keep: a context that cannot be made now may be later)."""
    try:
        ctx = cl.Context([d])
    except (cl.LogicError, cl.RuntimeError, cl.Error) as e:
        return f"no context: {e}", False
    probe_contexts.append(ctx)
    prg = cl.Program(ctx, _PROBE_SOURCE)
    try:
        prg.build()
        return None, True
    except (cl.LogicError, cl.RuntimeError, cl.Error) as e:
        try:
            log = prg.get_build_info(d, cl.program_build_info.LOG)
        except (cl.LogicError, cl.RuntimeError, cl.Error):
            log = ""
        lines = [ln.strip() for ln in (log or str(e)).splitlines() if ln.strip()]
        return next((ln for ln in lines if "error" in ln.lower()), lines[0] if lines else str(e)), True


def _enumerate() -> list[tuple[DeviceInfo, "cl.Device"]]:
    out: list[tuple[DeviceInfo, cl.Device]] = []
    UNUSABLE.clear()
    for plat in _platforms():
        try:
            devs = plat.get_devices()
        except (cl.LogicError, cl.RuntimeError, cl.Error):  # DEVICE_NOT_FOUND on empty platforms
            continue
        for d in devs:
            fault = compiler_fault(plat, d)
            if fault is not None:
                UNUSABLE.append(f"{plat.name.strip()} ({plat.version.strip()}): {d.name.strip()}: "
                                f"its compiler fails: {fault}")
                continue
            info = DeviceInfo(
                index=len(out),
                platform=plat.name.strip(),
                name=d.name.strip(),
                type=_type_name(d.type),
                version=d.version.strip(),
                driver_version=d.driver_version.strip(),
                compute_units=int(d.max_compute_units),
                global_mem_mib=int(d.global_mem_size) // MIB,
                max_alloc_mib=int(d.max_mem_alloc_size) // MIB,
            )
            out.append((info, d))
    if not out and UNUSABLE:
        raise DeviceError("no OpenCL device can build kernels:\n" + _unusable_note() + "\n" + UNUSABLE_FIX)
    if not out:
        raise DeviceError("OpenCL platforms found but they expose no devices. " + NO_PLATFORM_MESSAGE)
    return out


UNUSABLE_FIX = ("PoCL from pip (pocl-binary-distribution 3.0, LLVM 14) does not know the newest CPUs; "
                "Debian's PoCL does: `apt install pocl-opencl-icd` (its platform is found beside pip's)")


def _unusable_note() -> str:
    return "\n".join(f"  (left out) {u}" for u in UNUSABLE)


def list_devices() -> list[DeviceInfo]:
    """All devices of all platforms, with global indices."""
    return [info for info, _ in _enumerate()]


#: platforms that are debugging tools, never picked by default (Oclgrind reports itself as
#: a GPU; select it by name: --device oclgrind / MLTCL_DEVICE=oclgrind)
_NOT_DEFAULT = ("oclgrind",)


def _default_index(infos: Sequence[DeviceInfo]) -> int:
    usable = [i for i in infos if not any(t in i.platform.lower() for t in _NOT_DEFAULT)] or list(infos)
    for kind in ("gpu", "cpu"):
        for i in usable:
            if i.type == kind:
                return i.index
    return usable[0].index


def _match(spec: str | int, infos: Sequence[DeviceInfo]) -> DeviceInfo:
    def available() -> str:
        rows = [f"  [{i.index}] {i.platform}: {i.name} ({i.type})" for i in infos]
        return "available devices:\n" + "\n".join(rows + ([_unusable_note()] if UNUSABLE else []))

    if isinstance(spec, (int, np.integer)) or (isinstance(spec, str) and spec.strip().lstrip("-").isdigit()):
        idx = int(spec)
        if 0 <= idx < len(infos):
            return infos[idx]
        raise DeviceError(f"device index {idx} out of range\n{available()}")
    parts = [p.strip().lower() for p in str(spec).split(":") if p.strip()]
    if not parts:
        raise DeviceError(f"empty device spec {spec!r}\n{available()}")
    for i in infos:
        if all(p in i.haystack for p in parts):
            return i
    raise DeviceError(f"no OpenCL device matches {str(spec)!r}\n{available()}")


class Device:
    """One OpenCL device with its context and an in-order profiling queue."""

    def __init__(self, cl_device: "cl.Device", info: DeviceInfo | None = None):
        self.cl_device = cl_device
        self.info = info
        self.ctx = cl.Context([cl_device])
        self.queue = cl.CommandQueue(
            self.ctx, cl_device, properties=cl.command_queue_properties.PROFILING_ENABLE)
        self.name = cl_device.name.strip()
        self.platform_name = cl_device.platform.name.strip()
        self.version = cl_device.version.strip()
        self.driver_version = cl_device.driver_version.strip()
        self.description = f"{self.name} ({self.platform_name}, {self.version}, {self.driver_version})"
        self.is_gpu = bool(cl_device.type & cl.device_type.GPU)
        self.is_cpu = bool(cl_device.type & cl.device_type.CPU)
        self.global_mem_mib = int(cl_device.global_mem_size) / MIB
        self.max_alloc_mib = int(cl_device.max_mem_alloc_size) / MIB
        # Oclgrind's uninitialised-value checker (OCLGRIND_UNINITIALIZED, read when the context
        # is made) keeps its shadow-memory pool per thread, made in the context's thread and
        # in its own work-group threads only: a buffer write from any other thread dereferences
        # no pool (a segmentation fault in Uninitialized::hostMemoryStore, Oclgrind 21.10), so
        # mltcl then makes every host call from this thread (units.run_units runs lanes inline)
        self.host_thread_only = ("oclgrind" in self.platform_name.lower()
                                 and os.environ.get("OCLGRIND_UNINITIALIZED", "0") not in ("", "0"))
        # It also sizes a buffer's shadow by the last thing that made one: a host write
        # (of part of the buffer: its size), or a freed buffer's shadow for the next buffer
        # given the same index; words past that size then read as uninitialised whatever a
        # kernel writes. So then no buffer is freed before the Device is, an empty() buffer
        # is passed to a kernel that does nothing (a launch makes the full-size shadow,
        # uninitialised), and write() writes whole buffers.
        self._kept_buffers: list | None = [] if self.host_thread_only else None
        self._touch_kernel = None
        self._programs: dict[tuple[str, str], cl.Program] = {}
        self.last_build_info: _program.BuildInfo | None = None

    def __repr__(self) -> str:
        return f"<mltcl Device {self.description}>"

    # ------------------------------------------------------------------ programs
    def build(self, entry_files: Sequence[str] | str, defines: Mapping[str, Any] | None = None,
              prefix: str = "") -> "cl.Program":
        """Assemble and build (memoized per (source, options) in this Device)."""
        source = _program.assemble(entry_files, prefix)
        options = _program.make_options(defines)
        key = (source, options)
        prg = self._programs.get(key)
        if prg is None and _program.wait_for_prebuild(self, source, options):
            prg = self._programs.get(key)
        if prg is None:
            prg = _program.build_source(self, source, options)
            self._programs[key] = prg
        self.last_build_info = getattr(prg, "mltcl_build_info", None)
        return prg

    # ------------------------------------------------------------------ memory
    def _memory_error(self, nbytes: int, what: str, err: BaseException) -> DeviceMemoryError:
        return DeviceMemoryError(
            f"could not allocate {what} of {nbytes / MIB:.1f} MiB on {self.name}: "
            f"device max single allocation is {self.max_alloc_mib:.0f} MiB, global memory "
            f"{self.global_mem_mib:.0f} MiB ({err})")

    def _keep(self, buf: "cl.Buffer", touch: bool = False) -> "cl.Buffer":
        if self._kept_buffers is not None:
            self._kept_buffers.append(buf)
            if touch:
                if self._touch_kernel is None:
                    prg = cl.Program(self.ctx, "__kernel void mltcl_touch(__global uchar* b) { }").build()
                    self._touch_kernel = cl.Kernel(prg, "mltcl_touch")
                self._touch_kernel.set_arg(0, buf)
                cl.enqueue_nd_range_kernel(self.queue, self._touch_kernel, (1,), None).wait()
        return buf

    def write(self, buf: "cl.Buffer", host_array: np.ndarray) -> None:
        """Write ``host_array`` to the start of ``buf`` (blocking); on a host_thread_only
        device the rest of the buffer is written too, with zeros."""
        arr = np.ascontiguousarray(host_array)
        if self._kept_buffers is not None and arr.nbytes < buf.size:
            full = np.zeros(buf.size, np.uint8)
            full[:arr.nbytes] = arr.view(np.uint8).ravel()
            arr = full
        cl.enqueue_copy(self.queue, buf, arr).wait()

    def shares_host_memory(self, host_array: np.ndarray) -> bool:
        """Whether :meth:`buffer` with ``share=True`` would use ``host_array``'s memory in
        place: a CPU device (not Oclgrind's checker) and a non-empty C-contiguous array
        starting on the device's CL_DEVICE_MEM_BASE_ADDR_ALIGN (layout.aligned_empty)."""
        align = max(int(self.cl_device.mem_base_addr_align) // 8, 1)
        return (self.is_cpu and not self.is_gpu and self._kept_buffers is None and host_array.nbytes > 0
                and host_array.flags.c_contiguous and host_array.ctypes.data % align == 0)

    def buffer(self, host_array: np.ndarray, writable: bool = False, share: bool = False) -> "cl.Buffer":
        """A device buffer initialised from ``host_array`` (16 bytes if it is empty).
        ``share``: where :meth:`shares_host_memory`, the buffer is ``host_array``'s memory
        (CL_MEM_USE_HOST_PTR: no copy, no fresh pages; the buffer keeps the array alive),
        so the caller must not change the array while the buffer is in use; elsewhere a copy."""
        arr = np.ascontiguousarray(host_array)
        mf = cl.mem_flags
        access = mf.READ_WRITE if writable else mf.READ_ONLY
        nbytes = int(arr.nbytes)
        if nbytes > int(self.cl_device.max_mem_alloc_size):
            raise self._memory_error(nbytes, "buffer", RuntimeError("exceeds CL_DEVICE_MAX_MEM_ALLOC_SIZE"))
        try:
            if nbytes == 0:
                return self._keep(cl.Buffer(self.ctx, access | mf.COPY_HOST_PTR, hostbuf=np.zeros(16, np.uint8)))
            use = mf.USE_HOST_PTR if share and self.shares_host_memory(arr) else mf.COPY_HOST_PTR
            return self._keep(cl.Buffer(self.ctx, access | use, hostbuf=arr))
        except (cl.MemoryError, cl.RuntimeError, cl.LogicError) as e:
            if _program.is_memory_error(e):
                raise self._memory_error(nbytes, "buffer", e) from None
            raise

    def empty(self, nbytes: int, writable: bool = True) -> "cl.Buffer":
        """An uninitialised device buffer of ``nbytes`` (at least 16)."""
        mf = cl.mem_flags
        size = max(int(nbytes), 16)
        if size > int(self.cl_device.max_mem_alloc_size):
            raise self._memory_error(size, "buffer", RuntimeError("exceeds CL_DEVICE_MAX_MEM_ALLOC_SIZE"))
        try:
            return self._keep(cl.Buffer(self.ctx, mf.READ_WRITE if writable else mf.READ_ONLY, size=size), touch=True)
        except (cl.MemoryError, cl.RuntimeError, cl.LogicError) as e:
            if _program.is_memory_error(e):
                raise self._memory_error(size, "buffer", e) from None
            raise

    def launch(self, kernel: "cl.Kernel", global_size: int, *args: Any, **kw: Any) -> "cl.Event":
        return _program.launch(self.queue, kernel, global_size, *args, **kw)


def select_device(spec: str | int | None = None) -> Device:
    """By argument, else ``$MLTCL_DEVICE``, else first GPU, else first CPU."""
    pairs = _enumerate()
    infos = [i for i, _ in pairs]
    if spec is None or (isinstance(spec, str) and not spec.strip()):
        env = os.environ.get(ENV_DEVICE, "").strip()
        spec = env or None
    info = infos[_default_index(infos)] if spec is None else _match(spec, infos)
    try:
        return Device(pairs[info.index][1], info)
    except (cl.LogicError, cl.RuntimeError, cl.Error) as e:
        raise DeviceError(f"could not open OpenCL device {info.platform}: {info.name}: {e}") from e


def select_devices(spec: str | int | Sequence | None = None) -> list[Device]:
    """One or several devices: ``"all"`` (every device but debugging tools such as
    Oclgrind), a comma-separated list (``"0,2"``, ``"gpu,cpu"``), a sequence of specs,
    or one spec as :func:`select_device` takes it (``None``: ``$MLTCL_DEVICE``, which may
    itself be ``all`` or a list). Each device gets its own context and queue."""
    if spec is None or (isinstance(spec, str) and not spec.strip()):
        spec = os.environ.get(ENV_DEVICE, "").strip() or None
    if spec is None or isinstance(spec, (int, np.integer)):
        return [select_device(spec)]
    pairs = _enumerate()
    infos = [i for i, _ in pairs]
    if isinstance(spec, str) and spec.strip().lower() == "all":
        chosen = [i for i in infos if not any(t in i.platform.lower() for t in _NOT_DEFAULT)] or infos
    else:
        parts = spec.split(",") if isinstance(spec, str) else list(spec)
        if not parts or any(not str(p).strip() for p in parts):
            raise DeviceError(f"empty entry in device list {spec!r}")
        chosen = [_match(p.strip() if isinstance(p, str) else p, infos) for p in parts]
        if len({i.index for i in chosen}) != len(chosen):
            raise DeviceError(f"device list {spec!r} names a device twice")
    out = []
    for info in chosen:
        try:
            out.append(Device(pairs[info.index][1], info))
        except (cl.LogicError, cl.RuntimeError, cl.Error) as e:
            raise DeviceError(f"could not open OpenCL device {info.platform}: {info.name}: {e}") from e
    return out


def describe_devices() -> str:
    """A table of devices for ``mltcl devices``; ``*`` marks the default."""
    infos = list_devices()
    default = _default_index(infos)
    env = os.environ.get(ENV_DEVICE, "").strip()
    chosen = None
    if env:
        try:
            chosen = _match(env, infos).index
        except DeviceError:
            chosen = None
    mark_idx = chosen if chosen is not None else default
    rows = [("", "#", "type", "platform", "device", "CUs", "mem MiB", "max alloc MiB", "version")]
    for i in infos:
        rows.append(("*" if i.index == mark_idx else "", str(i.index), i.type, i.platform, i.name,
                     str(i.compute_units), str(i.global_mem_mib), str(i.max_alloc_mib), i.version))
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    note = (f"* = selected by {ENV_DEVICE}={env}" if chosen is not None
            else "* = default (first GPU, else first CPU); override with --device or "
                 f"{ENV_DEVICE}=<index|substring>")
    if env and chosen is None:
        note += f"\n(warning: {ENV_DEVICE}={env!r} matches no device)"
    if UNUSABLE:
        note += "\n" + _unusable_note()
    return "\n".join(lines + [note])
