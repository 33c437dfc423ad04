"""What the Metropolis integrators (pssmlt, mmlt, mlt) share in setting up their chains: the
default chain count, the render's job, the engine over its devices or cluster, the
primary-sample step ranges, and the primary-sample lines of the CLI's summary."""
from __future__ import annotations

import numpy as np

from mltcl import memory
from mltcl.cluster_mlt import ClusterEngine
from mltcl.device.constants import PSS_CAMERA
from mltcl.errors import ParameterError
from mltcl.integrators import units
from mltcl.integrators.chain_engine import NCOUNT
from mltcl.integrators.mlt_multi import MultiEngine
from mltcl.integrators.passes import film_padding


def default_chains(device) -> int:
    """Chains of pssmlt (and of mmlt and mlt on a GPU) unless the chains setting says."""
    return 65536 if device.is_gpu else 4096


def pss_steps(settings, n_dims: int, width: int, height: int, film_x: int = PSS_CAMERA["film_x"]) -> np.ndarray:
    """Small-step ranges (s1, s2) per dimension: the settings' step_s1/s2, and for the film
    coordinates film_x, film_x + 1 steps of film_step_px pixels down to 1/16 of that."""
    steps = np.empty((n_dims, 2), np.float32)
    steps[:, 0], steps[:, 1] = settings.step_s1, settings.step_s2
    for d, size in ((film_x, width), (film_x + 1, height)):
        s2 = min(settings.film_step_px / size, 0.5)
        steps[d] = (s2 / 16.0, s2)
    return steps


def chain_engine(job, make, n_chains: int, seed: int, n_dims: int, n_boot: int):
    """One device: its PrimarySampleChains; several: a MultiEngine over them (mltcl/integrators/mlt_multi.py);
    a cluster: a ClusterEngine (mltcl/cluster_mlt.py). The chains' state is planned first
    (mltcl/memory.py)."""
    devices = [c.device for c in job.contexts]
    change = "fewer chains (chains)"
    needs = [memory.Need(f"{n_chains} chains' primary-sample vectors ({n_dims} floats each)",
                         4 * n_dims * n_chains, "device", change),
             memory.Need(f"{n_chains} chains' state and counters", (4 * (9 + 4) + 4 * NCOUNT) * n_chains, "device",
                         change, single=False),
             memory.Need("a launch's splat records", 64 << 20, "device", change),
             memory.Need(f"{n_boot} bootstrap samples", 8 * n_boot, "host", "fewer bootstrap samples (bootstrap)"),
             memory.Need("the chains' state (a checkpoint's copy)", 4 * (n_dims + 13 + NCOUNT) * n_chains, "host",
                         change)]
    ctx = job.contexts[0] if job.contexts else job.host
    pad = film_padding(ctx.rfilter, ctx.rfilter_radius, ctx.rfilter_stddev)
    needs.append(memory.Need(f"a {ctx.packed.width} x {ctx.packed.height} film's float64 accumulators",
                             memory.film_bytes(ctx.packed.width, ctx.packed.height, pad), "host",
                             "a smaller film (width, height)"))
    memory.check(needs, devices)
    if job.client is not None:
        return ClusterEngine(job, make, n_chains, seed, n_dims)
    if len(job.contexts) == 1:
        return make(job.contexts[0], n_chains)
    return MultiEngine(job.contexts, make, n_chains, seed)


def chain_job(ctx, name: str, cluster: bool = False):
    """The render's Job (mltcl/integrators/units.py) for a Metropolis integrator: local
    devices, or a cluster where the integrator runs on one (``cluster``: its engine comes
    from chain_engine and its ``make`` pickles)."""
    job = units.job_of(ctx)
    if job.client is not None and not cluster:
        raise ParameterError(f"{name} renders on the devices of one process "
                             "(on a cluster: path, bdpt, pssmlt, mmlt, mlt)")
    return job


def pss_summary(st: dict) -> str:
    """Extra lines of the CLI's summary (registry.PSSMLT.summary; mmlt's begins with it)."""
    if "b" not in st:
        return ""
    pct = lambda v: "n/a" if v is None else f"{100 * v:.1f}%"  # noqa: E731
    return (f"b = {st['b']:.5g} (bootstrap {st.get('b_bootstrap', 0):.5g} +- {st.get('b_bootstrap_se', 0):.2g},"
            f" {st.get('bootstrap_samples')} samples; refined with {st.get('b_samples')} samples)"
            f"\n  acceptance: large {pct(st.get('acceptance_large'))}, small {pct(st.get('acceptance_small'))},"
            f" all {pct(st.get('acceptance'))}; zero-contribution proposals {pct(st.get('zero_fraction'))};"
            f" non-finite {st.get('nonfinite_proposals', 0)}; {st.get('chains')} chains")
