"""Memory planned before anything is allocated: each render stage lists what it will
allocate (:class:`Need`: what, bytes, host or device, one allocation or a total) and
:func:`check` compares it with the host's available memory and each device's global
memory and CL_DEVICE_MAX_MEM_ALLOC_SIZE. Too much is a :class:`MemoryPlanError` naming
the size needed and what to change, instead of an allocation failure mid-render."""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Iterable, Optional, Sequence

from mltcl.errors import ParameterError

MIB = 1 << 20


class MemoryPlanError(ParameterError):
    """A film, scene or chain state that will not fit in host or device memory."""


@dataclass(frozen=True)
class Need:
    what: str                 # e.g. "film accumulators (float64)"
    nbytes: int
    where: str                # "host" or "device"
    change: str               # what to change to need less, e.g. "a smaller film"
    single: bool = True       # one allocation (checked against the device's max allocation)
    per_copy: bool = False    # host: held once per unit in flight (x host_copies)
    copies: int = 1           # device: this many allocations of nbytes each


def _size(n: float) -> str:
    for unit, div in (("GiB", 1 << 30), ("MiB", MIB), ("KiB", 1 << 10)):
        if n >= div:
            return f"{n / div:.1f} {unit}"
    return f"{int(n)} bytes"


def host_available_bytes() -> Optional[int]:
    """MemAvailable from /proc/meminfo (Linux), else free physical pages; None if unknown.
    ``$MLTCL_HOST_MEMORY_MIB`` overrides it (tests, and hosts shared with other jobs)."""
    env = os.environ.get("MLTCL_HOST_MEMORY_MIB", "").strip()
    if env:
        try:
            return int(float(env) * MIB)
        except ValueError:
            raise ParameterError(f"MLTCL_HOST_MEMORY_MIB must be a number of MiB, got {env!r}") from None
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check(needs: Iterable[Need], devices: Sequence = (), host_copies: int = 1) -> None:
    """Raise MemoryPlanError if ``needs`` do not fit: host rows against the available host
    memory (rows with per_copy counted ``host_copies`` times), device rows against every
    device in ``devices`` (each single allocation below its max allocation, the total below
    its global memory)."""
    needs = list(needs)
    host = [n for n in needs if n.where == "host"]
    host_total = sum(n.nbytes * (host_copies if n.per_copy else 1) for n in host)
    avail = host_available_bytes()
    if host and avail is not None and host_total > avail:
        big = max(host, key=lambda n: n.nbytes * (host_copies if n.per_copy else 1))
        raise MemoryPlanError(
            f"this render needs {_size(host_total)} of host memory, {_size(avail)} is available; "
            f"the largest part is {big.what} ({_size(big.nbytes)}"
            + (f" x {host_copies} in flight" if big.per_copy else "") + f"): use {big.change}")
    dev_needs = [n for n in needs if n.where == "device"]
    for d in devices:
        max_alloc = int(d.max_alloc_mib * MIB)
        for n in dev_needs:
            if n.single and n.nbytes > max_alloc:
                raise MemoryPlanError(
                    f"{n.what} needs one allocation of {_size(n.nbytes)} on {d.name}, whose largest "
                    f"allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE) is {_size(max_alloc)}: use {n.change}")
        total = sum(n.nbytes * n.copies for n in dev_needs)
        glob = int(d.global_mem_mib * MIB)
        if dev_needs and total > glob:
            big = max(dev_needs, key=lambda n: n.nbytes * n.copies)
            raise MemoryPlanError(
                f"this render needs {_size(total)} of memory on {d.name}, which has {_size(glob)}; "
                f"the largest part is {big.what} ({_size(big.nbytes)}"
                + (f" x {big.copies}" if big.copies > 1 else "") + f"): use {big.change}")


def film_bytes(width: int, height: int, pad: int) -> int:
    """Host bytes of a Film's float64 accumulators (r, g, b, weight + 3 splat channels)."""
    return 7 * 8 * (width + 2 * pad) * (height + 2 * pad)


def scene_needs(packed) -> list:
    """The packed scene's device buffers."""
    rows = [Need(f"scene buffer {name}", int(getattr(packed, name).nbytes), "device",
                 "a scene with fewer triangles or smaller textures")
            for name in packed.BUFFERS]
    return rows
