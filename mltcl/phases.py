"""The phases of a Metropolis render before its chains run (pssmlt's bootstrap; mmlt's direct
image, candidate pools and BDPT passes; mlt's BDPT passes, side part and bootstrap): what
each step did, finished or partial, and the image those steps give.

:class:`Phases` keeps each step's result by name (numpy arrays), recorded inside a
:func:`mltcl.signals.critical` section together with the work, so that a stop signal sees
every step either before or after a batch, never half-way. A stop before the chains (and
every ``checkpoint_every`` seconds, for a kill) writes them as a checkpoint of kind
``phases`` (:func:`save`) with the image's films; ``--resume`` of such a checkpoint gives
the steps back (:meth:`Phases.get`): a finished step is not run again, a partial one goes
on from its last batch (the work of the batch in progress at the stop is redone).

:class:`PhaseImage` is the image a stop there writes: the sum of parts, each an unbiased
image of the samples so far (BDPT's normalisation passes; pssmlt's bootstrap samples;
mmlt's first candidate pool with its direct image), combined with weights by their samples
per pixel.
"""
from __future__ import annotations

import time as _time
from typing import Dict, Optional

import numpy as np

from mltcl import checkpoint as ckm
from mltcl.device.constants import SPLAT
from mltcl.film import Film
from mltcl.signals import critical

#: checkpoint arrays: "phase.<step>.<name>" (a step's result), "image.<part>.<film state>"
STEP_PREFIX = "phase."
IMAGE_PREFIX = "image."
#: called as HOOK(phases) when a step begins and after every step's record (tests stop
#: renders in a given phase here, as a stop signal would at the end of the batch)
HOOK = None


class PhaseImage:
    """The image of a Metropolis render's phases before its chains: parts by name, each a
    film and its samples per pixel ``spp`` (a float: pool points count as a fraction of a
    BDPT sample). ``bdpt`` parts (the normalisation passes, mltcl/integrators/normalisation.py
    length_means) are BDPT's film of camera samples plus light-tracing splats over spp;
    ``uniform`` parts (samples at uniformly drawn film positions: pssmlt's bootstrap, mmlt's
    pool) are splats over their samples: W H / n times the splat sum. The image is the
    parts' images weighted by their spp (fixed weights: still unbiased)."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.parts: Dict[str, list] = {}        # name -> [kind, Film, spp, samples, addend]

    def _part(self, name: str, kind: str) -> list:
        if name not in self.parts:
            c = self.ctx
            film = Film(c.packed.width, c.packed.height, c.rfilter, radius=c.rfilter_radius, stddev=c.rfilter_stddev)
            self.parts[name] = [kind, film, 0.0, 0, None]
        return self.parts[name]

    @property
    def spp(self) -> float:
        return float(sum(p[2] for p in self.parts.values()))

    def add(self, cam: np.ndarray, splats: np.ndarray, spp: int, part: str = "bdpt") -> None:
        """A BDPT pass's records (out_cam, out_splat as the device wrote them) of spp samples
        per pixel."""
        with critical():                 # a stop signal waits until film and spp agree
            p = self._part(part, "bdpt")
            p[1].add_samples(*SPLAT.film_rgb(SPLAT.kept(cam)))
            kept = SPLAT.kept(splats)
            if len(kept):
                p[1].add_splats(*SPLAT.film_rgb(kept))
            p[2] += int(spp)

    def add_uniform(self, part: str, xy: np.ndarray, rgb: np.ndarray, samples: int, spp_per_sample: float,
                    addend: Optional[np.ndarray] = None) -> None:
        """``samples`` samples at uniform film positions (xy, pixels) with values rgb (rows
        of zero value may be left out); each counts spp_per_sample / (W H) samples per pixel.
        ``addend``: an image (H, W, 3) of the paths these samples leave out, added to the
        part's (mmlt's pool: its direct image)."""
        with critical():
            p = self._part(part, "uniform")
            if addend is not None:
                p[4] = np.asarray(addend, np.float64)
            keep = np.any(np.asarray(rgb) != 0, axis=1)
            if keep.any():
                p[1].add_splats(np.asarray(xy, np.float32)[keep], np.asarray(rgb, np.float32)[keep])
            p[3] += int(samples)
            p[2] = p[3] * float(spp_per_sample) / (p[1].width * p[1].height)

    def _part_image(self, p) -> np.ndarray:
        kind, film, spp, n, addend = p
        if kind == "bdpt":
            return film.develop().astype(np.float64) + film.splat_sum() / max(spp, 1e-300)
        img = film.splat_sum() * (film.width * film.height / max(n, 1))
        return img if addend is None else img + addend

    def image(self) -> Optional[np.ndarray]:
        """The parts' images weighted by their spp; None before any sample."""
        parts = [p for p in self.parts.values() if p[2] > 0]
        if not parts:
            return None
        total = sum(p[2] for p in parts)
        img = sum(self._part_image(p) * (p[2] / total) for p in parts)
        return np.asarray(img, np.float32)

    def state(self) -> Dict[str, np.ndarray]:
        out = {}
        for name, (kind, film, spp, n, addend) in self.parts.items():
            fs = film.state()
            pre = f"{IMAGE_PREFIX}{name}."
            out.update({pre + "acc": fs["acc"], pre + "spl": fs["spl"], pre + "counts": fs["counts"],
                        pre + "meta": np.array([1.0 if kind == "bdpt" else 0.0, spp, n], np.float64)})
            if addend is not None:
                out[pre + "addend"] = addend
        return out

    def load_state(self, arrays: Dict[str, np.ndarray]) -> None:
        names = {k[len(IMAGE_PREFIX):].rsplit(".", 1)[0] for k in arrays if k.startswith(IMAGE_PREFIX)}
        for name in sorted(names):
            pre = f"{IMAGE_PREFIX}{name}."
            is_bdpt, spp, n = (float(v) for v in arrays[pre + "meta"])
            p = self._part(name, "bdpt" if is_bdpt else "uniform")
            p[1].load_state({"acc": arrays[pre + "acc"], "spl": arrays[pre + "spl"], "counts": arrays[pre + "counts"]})
            p[2], p[3] = spp, int(n)
            p[4] = arrays.get(pre + "addend")


class Phases:
    """The steps of a render before its chains, by name (see the module docstring).
    ``current``: the step running now (the statistic ``phase`` of a render stopped there)."""

    def __init__(self, job, resumed: Optional[Dict[str, np.ndarray]] = None):
        self.job = job
        self.steps: Dict[str, Dict[str, np.ndarray]] = {}
        self.image_state: Dict[str, np.ndarray] = {}
        self.current = "setup"
        self.step = ""                          # the step running now (its name in the checkpoint)
        self.t0 = _time.perf_counter()
        self.last_save = self.t0
        for k, v in (resumed or {}).items():
            if k.startswith(STEP_PREFIX):
                step, name = k[len(STEP_PREFIX):].rsplit(".", 1)
                self.steps.setdefault(step, {})[name] = v
            elif k.startswith(IMAGE_PREFIX):
                self.image_state[k] = v

    def enter(self, step: str, phase: Optional[str] = None) -> Optional[Dict[str, np.ndarray]]:
        """Step ``step`` begins (or resumes): it becomes ``current``; what it recorded before
        (a resumed checkpoint's, or earlier in this render), else None. ``phase``: the
        statistic's name for it (default: the step's)."""
        self.current, self.step = phase or step, step
        if HOOK is not None:
            HOOK(self)
        return self.steps.get(step)

    def get(self, step: str) -> Optional[Dict[str, np.ndarray]]:
        return self.steps.get(step)

    def done(self, step: str) -> Optional[Dict[str, np.ndarray]]:
        """The step's result if it finished (recorded with done=True), else None."""
        st = self.steps.get(step)
        return st if st is not None and int(st.get("done", 0)) else None

    def put(self, step: str, done: bool = False, **arrays) -> None:
        """Record the step's result so far (``done``: finished). Call it inside the critical
        section of the work it records. The arrays are kept, not copied: pass arrays (or
        prefixes of arrays) that later work does not change."""
        with critical():
            self.steps[step] = dict({k: np.asarray(v) for k, v in arrays.items()}, done=np.asarray(int(done)))
            if self.job.checkpoint and _time.perf_counter() - self.last_save >= self.job.checkpoint_every_s:
                save(self.job)
            if HOOK is not None:
                HOOK(self)

    def run(self, step: str, fn, phase: Optional[str] = None) -> Dict[str, np.ndarray]:
        """A step that keeps nothing partial: its finished result, else fn()'s (a dict of
        arrays), recorded as finished."""
        st = self.done(step)
        if st is not None:
            self.current, self.step = phase or step, step
            return st
        self.enter(step, phase)
        out = fn()
        self.put(step, done=True, **out)
        return self.steps[step]

    def arrays(self) -> Dict[str, np.ndarray]:
        return {f"{STEP_PREFIX}{s}.{k}": v for s, d in self.steps.items() for k, v in d.items()}


def phases_of(job) -> Phases:
    """The job's Phases (from the checkpoint it resumes, if of kind phases; made on first use)."""
    if job.phases is None:
        ck = job.resume
        job.phases = Phases(job, ck.arrays if ck is not None and ck.header.get("kind") == "phases" else None)
    return job.phases


def image_of(ctx) -> Optional[PhaseImage]:
    """The render's PhaseImage (on its Job, made on first use, with a resumed checkpoint's
    films); None without a Job."""
    job = getattr(ctx, "job", None)
    if job is None:
        return None
    if job.pass_image is None:
        job.pass_image = PhaseImage(ctx)
        ph = phases_of(job)
        if ph.image_state:
            job.pass_image.load_state(ph.image_state)
    return job.pass_image


def chains_resumed(job) -> bool:
    """Whether the job resumes a checkpoint of running chains (not of the phases before)."""
    return job.resume is not None and job.resume.header.get("kind") == "chains"


def save(job) -> None:
    """Write the job's phases and image as a checkpoint of kind phases (with a checkpoint file)."""
    if not job.checkpoint or job.phases is None:
        return
    with critical():
        ph = job.phases
        arrays = ph.arrays()
        if job.pass_image is not None:
            arrays.update(job.pass_image.state())
        else:
            arrays.update(ph.image_state)
        before = float(job.resume.header.get("seconds", 0.0)) if job.resume is not None else 0.0
        header = dict(job.header, kind="phases", phase=ph.current, n_samples=0,
                      seconds=before + _time.perf_counter() - ph.t0)
        ckm.write(job.checkpoint, header, arrays)
        ph.last_save = _time.perf_counter()
