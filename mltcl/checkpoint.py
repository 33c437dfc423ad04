"""Checkpoints: the state of a render written every ``checkpoint_every`` seconds and at the
end, so that a stopped or killed render resumes and loses only the work since the last one.

A checkpoint is a numpy ``.npz`` archive (zip, a CRC per member): ``header`` (JSON: the
format version, the integrator and every setting, the scene's hash, path and parameters,
the budget and the counters) plus the state arrays (film sums and counts; for pssmlt the
engine's chain buffers, mltcl/integrators/pssmlt.py). Its ``kind``: ``samples`` (path,
bdpt), ``chains`` (a Metropolis render's running chains) or ``phases`` (a Metropolis
render stopped before its chains: the steps done so far, mltcl/phases.py). It is written to ``FILE.tmp``,
flushed to disk, then renamed over ``FILE`` (``os.replace`` is atomic), so a kill at any
moment leaves either the previous checkpoint or the new one, never a torn file.

Resuming checks the scene's hash (of the compiled scene buffers, the camera and the film)
and the settings; a mismatch, or a corrupted or truncated file, is a
:class:`CheckpointError` naming the file and what differs.
"""
from __future__ import annotations

import hashlib
import json
import os
import time as _time
import zipfile
from typing import Any, Dict, Mapping

import numpy as np

from mltcl.errors import MltclError
from mltcl.signals import critical

FORMAT = "mltcl-checkpoint"
VERSION = 1
#: settings that may differ between a checkpoint and its resumption (the budget)
BUDGET_SETTINGS = ("spp", "time")


class CheckpointError(MltclError):
    """A checkpoint that cannot be written, read or resumed with these settings."""


def scene_hash(packed, camera_spec: Mapping[str, Any]) -> str:
    """sha256 of the compiled scene (every buffer and count the kernels get) and the film
    (size and reconstruction filter)."""
    h = hashlib.sha256()
    for name in sorted(packed.BUFFERS):
        a = np.ascontiguousarray(getattr(packed, name))
        h.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    h.update(json.dumps(_plain(dict(camera_spec)), sort_keys=True).encode())
    h.update(json.dumps(_plain(packed.kernel_defines()), sort_keys=True).encode())
    return h.hexdigest()


def _plain(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def write(path: str, header: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> None:
    """Write atomically: FILE.tmp, fsync, rename over FILE."""
    tmp = path + ".tmp"
    doc = dict(header, format=FORMAT, version=VERSION)
    try:
        with open(tmp, "wb") as fh:
            np.savez(fh, header=np.frombuffer(json.dumps(_plain(doc)).encode(), np.uint8), **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as e:
        raise CheckpointError(f"cannot write checkpoint {path!r}: {e}") from e


class Checkpoint:
    """A checkpoint read back: ``header`` (dict) and ``arrays`` (name -> ndarray)."""

    def __init__(self, path: str, header: Dict[str, Any], arrays: Dict[str, np.ndarray]):
        self.path, self.header, self.arrays = path, header, arrays

    @property
    def integrator(self) -> str:
        return self.header["integrator"]

    def restore_film(self, film) -> None:
        try:
            film.load_state({"acc": self.arrays["film_acc"], "spl": self.arrays["film_spl"],
                             "counts": self.arrays["film_counts"]})
        except (KeyError, MltclError) as e:
            raise CheckpointError(f"checkpoint {self.path!r}: its film does not fit this render ({e})") from None

    def check(self, integrator: str, settings: Mapping[str, Any], scene_hash_: str) -> None:
        """Resuming this checkpoint with ``integrator``, ``settings`` and a scene of hash
        ``scene_hash_`` continues the same render, else CheckpointError."""
        h = self.header
        if integrator != h["integrator"]:
            raise CheckpointError(f"checkpoint {self.path!r} is a {h['integrator']} render, not {integrator}")
        if scene_hash_ != h["scene_hash"]:
            raise CheckpointError(
                f"checkpoint {self.path!r} was made with another scene (or scene parameters, film size or "
                f"filter) than {h.get('scene') or 'this one'}: its scene hash is {h['scene_hash'][:12]}, "
                f"this scene's {scene_hash_[:12]}")
        stored = h["settings"]
        for k, v in sorted(_plain(dict(settings)).items()):
            if k in BUDGET_SETTINGS:
                continue
            if k in stored and stored[k] != v:
                raise CheckpointError(f"checkpoint {self.path!r} was rendered with {k} = {stored[k]!r}; "
                                      f"resuming it with {k} = {v!r} would be another render")


def load(path: str) -> Checkpoint:
    """Read a checkpoint; a missing, corrupted, truncated or foreign file is a CheckpointError."""
    if not os.path.exists(path):
        raise CheckpointError(f"checkpoint {path!r} does not exist")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as e:
        raise CheckpointError(f"checkpoint {path!r} is corrupted or truncated ({type(e).__name__}: {e})") from None
    try:
        header = json.loads(bytes(arrays.pop("header")).decode())
    except (KeyError, ValueError, UnicodeDecodeError):
        raise CheckpointError(f"checkpoint {path!r} has no readable header: not an mltcl checkpoint") from None
    if header.get("format") != FORMAT:
        raise CheckpointError(f"{path!r} is not an mltcl checkpoint")
    if header.get("version") != VERSION:
        raise CheckpointError(f"checkpoint {path!r} has format version {header.get('version')}; "
                              f"this mltcl reads version {VERSION}")
    return Checkpoint(path, header, arrays)


def save_samples(path: str, job, pass_, st, elapsed_s: float, settings) -> None:
    """A sample-pass render (path, bdpt; mltcl/integrators/units.py): the film of the
    merged units, which units those are, and the counters."""
    fs = st.film.state()
    header = dict(job.header, kind="samples", n_samples=st.n_samples, pixel_samples=st.pixel_samples,
                  nonfinite=st.nonfinite, tile=pass_.tile,
                  seconds=st.seconds_before + elapsed_s, next_index=st.next_index,
                  next_base=st.next_base, beyond=[list(u) for u in st.beyond], spp_cap=pass_.spp_cap,
                  budget=job.header.get("budget", {"spp": settings.spp, "time": settings.time}))
    write(path, header, {"film_acc": fs["acc"], "film_spl": fs["spl"], "film_counts": fs["counts"]})


class ChainCheckpoints:
    """Checkpoints of a Metropolis render (pssmlt, mmlt: anything on mltcl/integrators/
    primary_sample.py): the engine's whole state (PrimarySampleChains.state: every chain buffer, b and
    its large-step sums, counters, iteration, the bootstrap), the splat film and the
    mutation budget's schedule. Called after every launch (run_chains' after_launch);
    writes when ``every_s`` has passed, and at the end (:meth:`save`)."""

    def __init__(self, job, eng, film, budget, then=None, extra=None):
        self.job, self.eng, self.film, self.budget, self.then = job, eng, film, budget, then
        self.extra = dict(extra or {})     # the integrator's own arrays (mmlt: its b_k passes)
        self.last = _time.perf_counter()
        self.seconds_before = float(job.resume.header["seconds"]) if job.resume is not None else 0.0

    @staticmethod
    def extra_of(ck) -> dict:
        """The integrator's own arrays saved with ``extra``."""
        return {k[6:]: v for k, v in ck.arrays.items() if k.startswith("extra_")}

    def restore(self) -> None:
        """Load the job's resumed checkpoint into the engine, film and budget."""
        ck = self.job.resume
        if ck.header.get("kind") != "chains":
            raise CheckpointError(f"checkpoint {ck.path!r} is not a Metropolis render's")
        eng_state = {k[4:]: v for k, v in ck.arrays.items() if k.startswith("eng_")}
        try:
            self.eng.load_state(eng_state)
        except (KeyError, MltclError) as e:
            raise CheckpointError(f"checkpoint {ck.path!r}: its chains do not fit this render ({e})") from None
        ck.restore_film(self.film)
        b = ck.header["budget_state"]
        self.budget.done, self.budget.launches, self.budget.first = int(b["done"]), int(b["launches"]), int(b["first"])

    def __call__(self, eng) -> None:
        if self.then is not None:
            self.then(eng)
        if self.job.checkpoint and _time.perf_counter() - self.last >= self.job.checkpoint_every_s:
            self.save()

    def save(self) -> None:
        if not self.job.checkpoint:
            return
        with critical():
            fs = self.film.state()
            arrays = {"eng_" + k: v for k, v in self.eng.state().items()}
            arrays.update(film_acc=fs["acc"], film_spl=fs["spl"], film_counts=fs["counts"])
            arrays.update({"extra_" + k: np.asarray(v) for k, v in self.extra.items()})
            b = self.budget
            ph = getattr(self.job, "phases", None)     # this run's time from its start, its phases included
            run_s = _time.perf_counter() - ph.t0 if ph is not None else b.elapsed
            header = dict(self.job.header, kind="chains", seconds=self.seconds_before + run_s,
                          n_samples=self.eng.stats.mutations / max(1, self.film.width * self.film.height),
                          mutations=self.eng.stats.mutations,
                          budget=self.job.header.get("budget", {"spp": self.job.header["settings"].get("spp"),
                                                                "time": self.job.header["settings"].get("time")}),
                          budget_state={"done": b.done, "launches": b.launches, "first": b.first})
            write(self.job.checkpoint, header, arrays)
            self.last = _time.perf_counter()
