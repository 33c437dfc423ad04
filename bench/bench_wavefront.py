"""Wavefront probe (issue 25, deliver item 2): would a wavefront split of the path tracer get
16-wide shading from PoCL's work-item vectoriser? Prints one JSON object

    {"bench": "wavefront", "commit": ..., "device": ..., "figures": {...}}

A wavefront path tracer (kernels/tests/wavefront_probe.cl) renders spp samples of every
pixel of cbox and ajar at the scene's max_depth, rr_depth 5, the queue compacted on the host
after each vertex (dead paths dropped): camera rays, then per vertex wf_intersect (closest
hit), wf_shade (path_li's loop body: emission with MIS, light sample, bsdf_eval,
bsdf_sample, roulette), wf_intersect of the compacted shadow rays (any hit), wf_connect.
Its radiance per sample is the megakernel's (path_trace_records) bit for bit
(tests/unit/test_wavefront_probe.py). Each vertex's queue (state and hits) is kept and the
stages timed on it again, contestants alternated over BENCH_REPS rounds (kernel times from
OpenCL profiling events, medians):

  shade      wf_shade, straight line: PoCL's work-item loop innermost (vectorisable)
  shade_loop the same shading WF_ITEMS=16 paths one after the other per work-item (the
             megakernel's shape: the work-item loop is not innermost, so scalar)
  shade_aos  straight line, array-of-structures state
  shade_diffuse  (scenes with diffuse BSDFs only) the specialised shade: triangles, diffuse
             without textures, triangle area lights, fixed-step light pick; shade_diffuse_aos
             the same with the AoS state
  shade_scalar  the diffuse-only shade written in scalars for the vectoriser (WF_SCALAR),
             which PoCL vectorises 8 wide; shade_scalar_aos with the AoS state;
             shade_scalar_loop 16 paths per work-item (not vectorised)
  shade_hint, shade_aos_hint, shade_diffuse_hint, shade_scalar_hint  the same with
             vec_type_hint(float4) (Intel's runtime then does not vectorise; PoCL ignores it)
  trace_w8, shadow_w8  single-ray traversal (wf_intersect) of the vertex's rays and of its
             compacted shadow rays; trace_p16, shadow_p16: the same rays through
             bvh_test_packet (16 per work-item; its defaults)
  connect    wf_connect
  compact    wf_traffic over the state's and hit's words at the queue's length (what one
             device-side compaction pass reads and writes)
  mega       the megakernel (path_trace_pixels) for the same samples

figures[scene]: per_sample_ns of each (summed over the vertices, divided by the samples),
time_<k>_over_shade, the paths per vertex, and the estimate
  wavefront_p16_ns = trace_p16 + shadow_p16 + the fastest general shade + connect + compact
against mega (speedup_p16 = mega / wavefront_p16; wavefront_w8_ns, speedup_w8 with
single-ray traversal; *_diffuse_*: with the fastest diffuse-only shade). figures["traffic"]: wf_traffic GB/s
(read + written) and ns per path at 24 and 48 words, queues of 2^16, 2^18, 2^20 paths.
Environment: MLTCL_DEVICE, BENCH_QUICK=1 (cbox only, 1 spp), BENCH_REPS (default 3),
BENCH_SPP (default 4), BENCH_SHADES (comma-separated shade contestants; default shade,
shade_loop, shade_aos, shade_diffuse, shade_diffuse_aos; on Intel's runtime name the
hinted ones: its vectorised wf_shade crashes its compiler or computes wrong shadow rays).
"""
from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import REPO, device_name, emit, log  # noqa: E402

import numpy as np  # noqa: E402
import pyopencl as cl  # noqa: E402

from mltcl.compile import compile_scene  # noqa: E402
from mltcl.device import select_device  # noqa: E402
from mltcl.device import kernel_args as K  # noqa: E402
from mltcl.device.constants import SPLAT  # noqa: E402
from mltcl.scene import load_scene  # noqa: E402

QUICK = os.environ.get("BENCH_QUICK", "") not in ("", "0")
REPS = int(os.environ.get("BENCH_REPS", "3"))
SPP = int(os.environ.get("BENCH_SPP", "1" if QUICK else "4"))
RR_DEPTH = 5
NULL = 0xFFFFFFFF
S, SH, H = K.wf_offsets("S"), K.wf_offsets("SH"), K.wf_offsets("H")
#: shade contestants: build options of wavefront_probe.cl over its defaults
SHADES = {"shade": {}, "shade_loop": {"WF_ITEMS": 16}, "shade_aos": {"WF_AOS": 1},
          "shade_diffuse": {"WF_DIFFUSE": 1}, "shade_diffuse_aos": {"WF_DIFFUSE": 1, "WF_AOS": 1},
          "shade_hint": {"WF_HINT": 1}, "shade_aos_hint": {"WF_AOS": 1, "WF_HINT": 1},
          "shade_diffuse_hint": {"WF_DIFFUSE": 1, "WF_HINT": 1},
          "shade_scalar": {"WF_DIFFUSE": 1, "WF_SCALAR": 1}, "shade_scalar_aos": {"WF_DIFFUSE": 1, "WF_SCALAR": 1, "WF_AOS": 1},
          "shade_scalar_loop": {"WF_DIFFUSE": 1, "WF_SCALAR": 1, "WF_ITEMS": 16},
          "shade_scalar_hint": {"WF_DIFFUSE": 1, "WF_SCALAR": 1, "WF_HINT": 1}}
SHADES = {k: SHADES[k] for k in os.environ.get("BENCH_SHADES", "shade,shade_loop,shade_aos,shade_diffuse,"
                                                                "shade_diffuse_aos,shade_scalar,shade_scalar_aos,"
                                                                "shade_scalar_loop").split(",")}


def event_s(ev) -> float:
    ev.wait()
    return (ev.profile.end - ev.profile.start) * 1e-9


class Probe:
    """wavefront_probe.cl built for scene ``ps`` with the options ``opts`` (over
    K.WF_PROBE_DEFINES)."""

    def __init__(self, dev, ps, scene_args, opts=None):
        self.dev, self.ps, self.scene = dev, ps, scene_args
        self.opts = {**dict(K.WF_PROBE_DEFINES), **(opts or {})}
        if self.opts["WF_DIFFUSE"]:
            self.opts["WF_CDF_STEPS"] = max(1, int(np.ceil(np.log2(max(ps.n_lights, 1)))))
        prg = dev.build(["tests/wavefront_probe.cl"], {**ps.kernel_defines(), **self.opts})
        self.k = {kn.name: cl.Kernel(prg, kn.name) for kn in K.WF_KERNELS}
        self.aos = bool(self.opts["WF_AOS"])
        self.items = int(self.opts["WF_ITEMS"])

    def launch(self, kn, items, per_item=1, local_size="auto", **args):
        """kn over ``items`` work (per_item of it per work-item), arguments by name."""
        if K.SCENE in kn.items:
            args["scene"] = self.scene
        return self.dev.launch(self.k[kn.name], (items + per_item - 1) // per_item, *kn.bind(**args),
                               local_size=local_size)

    def shade(self, state, hits, n, depth, seed, max_depth, shadow, alive):
        return self.launch(K.WF_SHADE, n, self.items, state=state, hits=hits, n=n, depth=depth, seed=seed,
                           max_depth=max_depth, rr_depth=RR_DEPTH, shadow=shadow, alive=alive)


def to_host(dev, buf, words, n, aos=False):
    """A device buffer of n records of ``words`` as a (words, n) host array (SoA)."""
    a = np.empty(words * n, np.float32)
    cl.enqueue_copy(dev.queue, a, buf).wait()
    return a.reshape(n, words).T if aos else a.reshape(words, n)


def layout(a, aos):
    """A (words, n) host array in the device order of an SoA or AoS probe."""
    return np.ascontiguousarray(a.T if aos else a)


def wavefront(probe, n, seed, max_depth, keep=False):
    """The wavefront path tracer over paths [0, n): radiance per path (n x 3) and, per
    vertex, (queue length, state, hits, shadow records) on the host (SoA) when ``keep``."""
    dev, aos = probe.dev, probe.aos
    st = dev.empty(4 * S["WORDS"] * n)
    probe.launch(K.WF_CAMERA, n, seed=seed, sample_base=0, n=n, state=st).wait()
    ids = np.arange(n)
    L = np.zeros((n, 3), np.float32)
    queues = []
    m = n
    for depth in range(max_depth):
        hits, shb, alive = dev.empty(4 * H["WORDS"] * m), dev.empty(4 * SH["WORDS"] * m), dev.empty(4 * m)
        probe.launch(K.WF_INTERSECT, m, rays=st, n=m, shadow=0, any_hit=0, hits=hits)
        state_in = to_host(dev, st, S["WORDS"], m, aos) if keep else None
        hits_in = to_host(dev, hits, H["WORDS"], m, aos) if keep else None
        probe.shade(st, hits, m, depth, seed, max_depth, shb, alive)
        occ = dev.empty(4 * H["WORDS"] * m)
        probe.launch(K.WF_INTERSECT, m, rays=shb, n=m, shadow=1, any_hit=1, hits=occ)
        probe.launch(K.WF_CONNECT, m, state=st, shadow=shb, hits=occ, n=m).wait()
        s_h = to_host(dev, st, S["WORDS"], m, aos)
        a = np.empty(m, np.uint32)
        cl.enqueue_copy(dev.queue, a, alive).wait()
        if keep:
            queues.append((m, state_in, hits_in, to_host(dev, shb, SH["WORDS"], m, aos)))
        live = a != 0
        L[ids[~live]] = s_h[S["L"]:S["L"] + 3, ~live].T
        if not live.any():
            break
        ids, m = ids[live], int(live.sum())
        st = dev.buffer(layout(s_h[:, live], aos), writable=True)
    else:
        L[ids] = s_h[S["L"]:S["L"] + 3, live].T
    return L, queues


def megakernel(dev, ps, scene_args, seed, spp, max_depth, records=True):
    """path.cl over the whole film, spp samples: radiance per sample in the wavefront's path
    order (records) and the kernel seconds, or the seconds of path_trace_pixels."""
    npix = int(ps.camera[0]["width"]) * int(ps.camera[0]["height"])
    kn = K.PATH_TRACE_RECORDS if records else K.PATH_TRACE_PIXELS
    prg = dev.build(["integrators/path.cl"], {**ps.kernel_defines(),
                                              ("MLT_PATH_RECORDS_ONLY" if records else "MLT_PATH_SUMS_ONLY"): 1})
    knl = cl.Kernel(prg, kn.name)
    nf = dev.empty(4)
    cl.enqueue_fill_buffer(dev.queue, nf, np.uint32(0), 0, 4).wait()
    out = dev.empty(4 * SPLAT.floats * npix * spp if records else 16 * npix)
    common = dict(scene=scene_args, seed=seed, sample_base=0, spp=spp, pixel_base=0, pixel_count=npix,
                  max_depth=max_depth, rr_depth=RR_DEPTH, n_nonfinite=nf)
    ev = dev.launch(knl, npix, *kn.bind(**common, **({"out_rec": out} if records else {"out_sum": out})))
    t = event_s(ev)
    if not records:
        return None, t
    rec = np.empty(SPLAT.floats * npix * spp, np.float32)
    cl.enqueue_copy(dev.queue, rec, out).wait()
    rec = rec.reshape(-1, SPLAT.floats)
    return rec[:, [SPLAT.offsets["r"], SPLAT.offsets["g"], SPLAT.offsets["b"]]], t


def packet_rays(state, hits_or_none, shadow=None):
    """bvh_test_packet's 8 floats per ray (o, d, tmax, time) of a queue's rays or, shadow
    given, of its valid shadow rays."""
    if shadow is None:
        r = np.stack([*state[S["O"]:S["O"] + 6], state[S["TMAX"]], state[S["TIME"]]], 1)
    else:
        v = shadow[SH["VALID"]] != 0
        r = np.stack([*shadow[SH["O"]:SH["O"] + 6, v], shadow[SH["TMAX"], v], shadow[SH["TIME"], v]], 1)
    return np.ascontiguousarray(r, np.float32)


def shadow_queue(shadow):
    """The valid shadow records of a queue, compacted (SoA)."""
    return np.ascontiguousarray(shadow[:, shadow[SH["VALID"]] != 0])


def bench_scene(dev, name, xml, spp, diffuse):
    scene = load_scene(xml)
    ps = compile_scene(scene, bvh_width=8, device=dev)
    sa = ps.upload(dev)
    max_depth = int(scene.defaults.options.get("max_depth", 8))
    npix = int(ps.camera[0]["width"]) * int(ps.camera[0]["height"])
    n = npix * spp
    log(name, "paths", n, "max_depth", max_depth)
    probes = {k: Probe(dev, ps, sa, o) for k, o in SHADES.items() if diffuse or not o.get("WF_DIFFUSE")}
    base = Probe(dev, ps, sa, {"WF_HINT": 1})      # the wavefront run: never vectorised by Intel's runtime
    L, queues = wavefront(base, n, 7, max_depth, keep=True)
    from bench_traverse import Tracer
    p16 = Tracer(dev, ps, {}, sa)
    ref, _ = megakernel(dev, ps, sa, 7, spp, max_depth)
    fig = {"paths": n, "max_depth": max_depth, "rr_depth": RR_DEPTH,
           "equal_to_megakernel": bool(np.array_equal(L, ref)),
           "queue": [q[0] for q in queues], "shadow_queue": [int((q[3][SH["VALID"]] != 0).sum()) for q in queues]}
    times = {k: [] for k in list(probes) + ["trace_w8", "shadow_w8", "trace_p16", "shadow_p16", "connect",
                                             "compact", "mega"]}
    up = []   # per vertex: device buffers of the queue
    for m, st, hits, shd in queues:
        sq = shadow_queue(shd)
        up.append(dict(m=m, st=st, hits=dev.buffer(np.ascontiguousarray(hits)),
                       st_aos=layout(st, True), hits_aos=dev.buffer(layout(hits, True)),
                       ms=sq.shape[1], sq=dev.buffer(sq), rays=dev.buffer(packet_rays(st, hits)),
                       srays=dev.buffer(packet_rays(st, None, shd)) if sq.shape[1] else None,
                       work=dev.empty(4 * S["WORDS"] * m), shb=dev.empty(4 * SH["WORDS"] * m),
                       alive=dev.empty(4 * m), hb=dev.empty(4 * H["WORDS"] * m), occ=dev.empty(4 * H["WORDS"] * max(sq.shape[1], 1)),
                       tr=dev.empty(4 * (S["WORDS"] + H["WORDS"]) * m), tr2=dev.empty(4 * (S["WORDS"] + H["WORDS"]) * m)))
    tr_probe = Probe(dev, ps, sa, {"WF_TRAFFIC_WORDS": S["WORDS"] + H["WORDS"]})
    for r in range(REPS + 1):          # round 0: warm-up
        tot = {k: 0.0 for k in times}
        for depth, q in enumerate(up):
            m = q["m"]
            for k, pr in probes.items():
                src = q["st_aos"] if pr.aos else q["st"]
                cl.enqueue_copy(dev.queue, q["work"], src).wait()
                tot[k] += event_s(pr.shade(q["work"], q["hits_aos"] if pr.aos else q["hits"], m, depth, 7, max_depth,
                                           q["shb"], q["alive"]))
            tot["trace_w8"] += event_s(base.launch(K.WF_INTERSECT, m, rays=dev_state(dev, q),
                                                   n=m, shadow=0, any_hit=0, hits=q["hb"]))
            if q["ms"]:
                tot["shadow_w8"] += event_s(base.launch(K.WF_INTERSECT, q["ms"], rays=q["sq"], n=q["ms"], shadow=1,
                                                        any_hit=1, hits=q["occ"]))
                tot["shadow_p16"] += sum(p16.trace(q["srays"], q["ms"], 1)[2])
            tot["connect"] += event_s(base.launch(K.WF_CONNECT, m, state=q["work"], shadow=q["shb"],
                                                  hits=q["hb"], n=m))
            tot["trace_p16"] += sum(p16.trace(q["rays"], m, 0)[2])
            tot["compact"] += event_s(tr_probe.launch(K.WF_TRAFFIC, m, src=q["tr"], n=m, dst=q["tr2"]))
        tot["mega"] = megakernel(dev, ps, sa, 7, spp, max_depth, records=False)[1]
        if r:
            for k in times:
                times[k].append(tot[k])
    ns = {k: float(np.median(v)) / n * 1e9 for k, v in times.items()}
    fig["per_sample_ns"] = {k: round(v, 2) for k, v in ns.items()}
    for k in probes:
        if k != "shade" and "shade" in probes:
            fig[f"time_{k}_over_shade"] = round(ns[k] / ns["shade"], 3)
    general = min((k for k in probes if not SHADES[k].get("WF_DIFFUSE")), key=ns.get)
    special = [k for k in probes if SHADES[k].get("WF_DIFFUSE")]
    for tag, k in [("", general)] + ([("_diffuse", min(special, key=ns.get))] if special else []):
        rest = ns[k] + ns["connect"] + ns["compact"]
        fig[f"wavefront{tag}_shade"] = k
        fig[f"wavefront{tag}_w8_ns"] = round(ns["trace_w8"] + ns["shadow_w8"] + rest, 2)
        fig[f"wavefront{tag}_p16_ns"] = round(ns["trace_p16"] + ns["shadow_p16"] + rest, 2)
        fig[f"speedup{tag}_w8"] = round(ns["mega"] / fig[f"wavefront{tag}_w8_ns"], 3)
        fig[f"speedup{tag}_p16"] = round(ns["mega"] / fig[f"wavefront{tag}_p16_ns"], 3)
    log(name, fig)
    return fig


def dev_state(dev, q):
    """A device copy of the queue's state (the rays wf_intersect reads)."""
    if "st_buf" not in q:
        q["st_buf"] = dev.buffer(np.ascontiguousarray(q["st"]))
    return q["st_buf"]


def bench_traffic(dev, ps, sa):
    out = {}
    for words in (24, 48):
        pr = Probe(dev, ps, sa, {"WF_TRAFFIC_WORDS": words})
        for logn in (16, 18, 20):
            n = 1 << logn
            src, dst = dev.buffer(np.ones(words * n, np.float32)), dev.empty(4 * words * n)
            ts = [event_s(pr.launch(K.WF_TRAFFIC, n, src=src, n=n, dst=dst)) for _ in range(REPS + 1)][1:]
            t = float(np.median(ts))
            out[f"w{words}_n2^{logn}"] = {"GBps": round(2 * 4 * words * n / t / 1e9, 2),
                                          "ns_per_path": round(t / n * 1e9, 3)}
    return out


def main():
    dev = select_device()
    figures = {"reps": REPS, "spp": SPP, "load": os.getloadavg()[0]}
    scenes = [("cbox", os.path.join(REPO, "scenes", "cbox.xml"), True)]
    if not QUICK:
        scenes.append(("ajar", os.path.join(REPO, "scenes", "ajar.xml"), False))
    for name, xml, diffuse in scenes:
        figures[name] = bench_scene(dev, name, xml, SPP, diffuse)
    ps = compile_scene(load_scene(scenes[0][1]), device=dev)
    figures["traffic"] = bench_traffic(dev, ps, ps.upload(dev))
    figures["load_end"] = os.getloadavg()[0]
    emit("wavefront", figures, device=device_name(dev))


if __name__ == "__main__":
    main()
