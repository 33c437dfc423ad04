"""What the Metropolis integrators (pssmlt, mmlt, mlt) share in setting up their chains: the
chains and bootstrap settings with their chosen defaults, the primary-sample settings and
statistics (pssmlt, mmlt), the render's job, the engine over its devices or cluster, the
primary-sample step ranges, and the primary-sample lines of the CLI's summary."""
from __future__ import annotations

import functools
from typing import Tuple

import numpy as np

from mltcl import memory
from mltcl.cluster_mlt import ClusterEngine
from mltcl.device.constants import PSS_CAMERA
from mltcl.errors import ParameterError
from mltcl.integrators import units
from mltcl.integrators.chain_engine import NCOUNT
from mltcl.integrators.mlt_multi import MultiEngine
from mltcl.integrators.passes import film_padding
from mltcl.integrators.primary_sample import PSS_COUNT_NAMES
from mltcl.integrators.spec import Chosen, Setting, Stat, int_setting, positive_float

#: chains on a GPU (every Metropolis integrator; on a CPU each declares its own)
GPU_CHAINS = 65536


def _chains_for(cpu: int, values, device) -> int:
    return GPU_CHAINS if device.is_gpu else cpu


def _bootstrap_for(per_chain: int, least: int, values, device) -> int:
    return max(per_chain * int(values.chains), least)


def chains_setting(cpu: int) -> Setting:
    """The chains setting; not given: ``cpu`` chains on a CPU, GPU_CHAINS on a GPU."""
    return int_setting("chains", None, "number of Markov chains",
                       chosen=Chosen(f"{cpu} on a CPU, {GPU_CHAINS} on a GPU", functools.partial(_chains_for, cpu)))


def bootstrap_setting(help: str, per_chain: int, least_log2: int, more: str = "") -> Setting:
    """The bootstrap setting; not given: max(per_chain x chains, 2^least_log2), ``more`` the
    integrator's own addition to that rule in words."""
    return int_setting("bootstrap", None, help, chosen=Chosen(
        f"max({per_chain} x chains, 2^{least_log2}){more}",
        functools.partial(_bootstrap_for, per_chain, 1 << least_log2)))


def pss_settings(cpu_chains: int, bootstrap: Setting, p_large: float, step_s1: float,
                 step_s2: float) -> Tuple[Setting, ...]:
    """The settings of the primary-sample Metropolis integrators (pssmlt, mmlt), with each
    one's defaults."""
    return (
        chains_setting(cpu_chains),
        Setting("p_large", float, p_large, "probability of a large-step mutation", minimum=0.0, maximum=1.0,
                must="in [0, 1]", metavar="P"),
        bootstrap,
        Setting("mis", bool, False, "combine large steps with multiple importance sampling"),
        # Kelemen's exponential small step, in PSS units. Kelemen et al. used [1/1024, 1/64];
        # smaller steps win on scenes lit through narrow gaps (bench_mlt on ajar at 30 s:
        # relMSE 0.38 with [1/4096, 1/512], 0.47 with [1/1024, 1/256], 0.53 with [1/1024, 1/128])
        positive_float("step_s1", step_s1, "smallest small-step size (PSS units)", metavar="S"),
        positive_float("step_s2", step_s2, "largest small-step size (PSS units)", metavar="S"),
        positive_float("film_step_px", 4.0, "largest film perturbation in pixels (smallest: 1/16 of it)",
                       metavar="PX"),
    )


#: the statistics of the primary-sample Metropolis integrators (pssmlt, mmlt)
PSS_STATS: Tuple[Stat, ...] = (
    Stat("chains", "number of chains"), Stat("mutations_per_pixel", "mutations per pixel"),
    Stat("bootstrap_samples", "bootstrap samples"), Stat("b", "normalisation b used for the image"),
    Stat("b_bootstrap", "b from the bootstrap"), Stat("b_bootstrap_se", "its standard error"),
    Stat("b_samples", "samples behind b"), Stat("bootstrap_seconds", "bootstrap wall time"),
    Stat("p_large", "large-step probability"), Stat("mis", "large-step MIS on"),
    Stat("pss_dims", "stored primary-sample dimensions per chain"),
    *(Stat(n, f"summed chain counter {n} (mltcl/integrators/primary_sample.py pss_counts)") for n in PSS_COUNT_NAMES),
    Stat("acceptance_large", "acceptance rate of large steps"),
    Stat("acceptance_small", "acceptance rate of small steps"), Stat("acceptance", "overall acceptance"),
    Stat("zero_fraction", "fraction of zero proposals"), Stat("mutations", "mutations executed"),
    Stat("mutations_per_s", "mutations per second"),
)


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
    """Extra lines of the CLI's summary (pssmlt's SPEC.summary; mmlt's begins with it)."""
    if "b" not in st:
        return ""
    pct = lambda v: "n/a" if v is None else f"{100 * v:.1f}%"  # noqa: E731
    return (f"b = {st['b']:.5g} (bootstrap {st.get('b_bootstrap', 0):.5g} +- {st.get('b_bootstrap_se', 0):.2g},"
            f" {st.get('bootstrap_samples')} samples; refined with {st.get('b_samples')} samples)"
            f"\n  acceptance: large {pct(st.get('acceptance_large'))}, small {pct(st.get('acceptance_small'))},"
            f" all {pct(st.get('acceptance'))}; zero-contribution proposals {pct(st.get('zero_fraction'))};"
            f" non-finite {st.get('nonfinite_proposals', 0)}; {st.get('chains')} chains")
