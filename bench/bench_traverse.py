"""Traversal micro-benchmark, binary vs wide BVH: prints one JSON object

    {"bench": "traverse", "commit": ..., "device": ..., "figures": {...}}

For each scene (cbox; ajar without its one sphere; cbox with a ~1.3 M-triangle icosphere;
BENCH_QUICK=1: cbox only) and each ray kind, the same rays are traced with
kernels/tests/bvh_test.cl for every BVH width (2 = binary, 4, 8) and, when embreex imports,
by Embree 4 through the same triangles (bench/embree_rays.py: one process per compute unit
of the device), the contestants alternated over BENCH_REPS rounds; the figure is the median
kernel time (OpenCL profiling events, warm-up launch excluded; Embree: the wall time of the
parallel trace) as Mrays/s. Packet contestants (PACKETS: kernels/tests/bvh_packet_test.cl,
16 rays per work-item through the 8-wide tree) trace the same rays in the same rounds.

ray kinds
  camera   pinhole camera rays through jittered pixel positions (coherent), closest hit
  bounce   cosine-distributed rays leaving the camera-ray hit points (incoherent), closest hit
  shadow   rays from the camera-ray hit points to uniformly chosen points on the emitters,
           any hit (stop at the first occluder), tmax just short of the light
  bounce_binned  the bounce rays sorted into 96 direction bins (binned)
  shadow_bounce  shadow rays from the bounce rays' hit points (the path's second vertex:
           incoherent origins, as every next-event ray after the first)

figures[scene][kind][f"w{width}"] = Mrays/s; figures[scene][kind]["speedup_8_over_2"];
figures[scene][kind]["p16"] (and each PACKETS name) = Mrays/s, [f"ratio_p16_over_w8"];
figures[scene][kind]["embree"] = Embree's Mrays/s, ["ratio_w8_over_embree"] (the issue-25
roofline: >= 0.5 wanted), ["embree_net"] and ["ratio_w8_over_embree_net"]: Embree's rate with
the binding's own cost taken out (the same number of rays that miss the scene's bounds, traced
in the same round, their time subtracted: embreex's per-ray loop, ~40 ns a ray, is most of
a small scene's time), ["embree_hit_fraction"] (agrees with hit_fraction up to rays
grazing edges); figures["embree"] = the worker count, or why Embree was not measured;
figures[scene]["build"][f"w{width}"] = compile_scene seconds; plus ray counts and hit rates.
Environment: MLTCL_DEVICE, BENCH_QUICK=1, BENCH_REPS (default 5), BENCH_RAYS (default 262144),
BENCH_EMBREE=0 (leave Embree out), BENCH_PACKETS (comma-separated PACKETS names, default all).
"""
from __future__ import annotations

import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import REPO, device_name, emit, log  # noqa: E402
import embree_rays  # noqa: E402

import numpy as np  # noqa: E402
import pyopencl as cl  # noqa: E402

from mltcl.compile import LIGHT_TRIANGLE, compile_scene  # noqa: E402
from mltcl.device import select_device  # noqa: E402
from mltcl.device.kernel_args import BVH_TEST_INTERSECT, BVH_TEST_PACKET  # noqa: E402
from mltcl.render import default_scene_path  # noqa: E402
from mltcl.scene import load_scene  # noqa: E402

QUICK = os.environ.get("BENCH_QUICK", "") not in ("", "0")
REPS = int(os.environ.get("BENCH_REPS", "5"))
N_RAYS = int(os.environ.get("BENCH_RAYS", str(1 << 16 if QUICK else 1 << 18)))
WIDTHS = (2, 4, 8)
#: packet contestants (kernels/tests/bvh_packet_test.cl on the 8-wide tree): build options of
#: geometry/bvh_packet.h. p16: its defaults (near to far by the first active ray, a stack
#: entry with at most 4 active rays finished ray by ray); p16d: never ray by ray; p16u: slot
#: order; p16c: rays dropped from a stack entry their hit is nearer than; p16pm: lane masks to
#: bits without AVX-512's vpmovd2m.
PACKETS = {"p16": {}, "p16d": {"MLT_PACKET_SPARSE": 0}, "p16u": {"MLT_PACKET_ORDER": 0},
           "p16c": {"MLT_PACKET_CULL": 1}, "p16pm": {"MLT_PACKET_PORTABLE_MASK": 1}}
PACKETS = {k: v for k, v in PACKETS.items() if k in os.environ.get("BENCH_PACKETS", ",".join(PACKETS)).split(",")}
EMBREE = os.environ.get("BENCH_EMBREE", "1") not in ("", "0")


class Tracer:
    """Rays through bvh_test.cl (one per work-item) or, ``packet`` given (its build options),
    through bvh_packet_test.cl (16 per work-item)."""

    def __init__(self, dev, ps, packet=None, scene=None):
        self.dev, self.ps = dev, ps
        self.sig = BVH_TEST_INTERSECT if packet is None else BVH_TEST_PACKET
        self.per_item = 1 if packet is None else 16
        entry = "tests/bvh_test.cl" if packet is None else "tests/bvh_packet_test.cl"
        prg = dev.build([entry], {**ps.kernel_defines(), **(packet or {})})
        self.knl = cl.Kernel(prg, self.sig.name)
        self.scene = ps.upload(dev) if scene is None else scene

    def trace(self, rays_buf, n, any_hit, reps=1):
        out_t, out_p = self.dev.empty(4 * n), self.dev.empty(4 * n)
        times = []
        for _ in range(reps):
            ev = self.dev.launch(self.knl, (n + self.per_item - 1) // self.per_item,
                                 *self.sig.bind(scene=self.scene, rays=rays_buf, n=n, any_hit=any_hit,
                                                out_t=out_t, out_prim=out_p))
            ev.wait()
            times.append((ev.profile.end - ev.profile.start) * 1e-9)
        t = np.empty(n, np.float32)
        p = np.empty(n, np.uint32)
        cl.enqueue_copy(self.dev.queue, t, out_t)
        cl.enqueue_copy(self.dev.queue, p, out_p).wait()
        return t, p, times


def camera_rays(ps, rng, n):
    c = ps.camera[0]
    w, h = int(c["width"]), int(c["height"])
    k = rng.integers(0, w * h, n)
    fx = (k % w) + rng.random(n)
    fy = (k // w) + rng.random(n)
    x = (1.0 - 2.0 * fx / w) * c["tan_half_x"]
    y = (1.0 - 2.0 * fy / h) * c["tan_half_y"]
    d = x[:, None] * c["axis_x"] + y[:, None] * c["axis_y"] + c["axis_z"][None, :]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    order = np.argsort(k, kind="stable")        # pixel order: coherent like a real launch
    rays = np.zeros((n, 8), np.float32)
    rays[:, :3] = c["pos"]
    rays[:, 3:6] = d[order]
    rays[:, 6] = 1e30
    return rays


def miss_rays(tris, n):
    """n rays that start outside the triangles' bounds and point away from them: what Embree
    does with them (one root box test) is the binding's per-ray cost."""
    lo, hi = tris.reshape(-1, 3).min(0), tris.reshape(-1, 3).max(0)
    rays = np.zeros((n, 8), np.float32)
    rays[:, :3] = hi + (hi - lo) + 1.0
    rays[:, 3:6] = 1.0 / np.sqrt(3.0)
    rays[:, 6] = 1e30
    return rays


def hit_frames(ps, rays, t, p):
    """Hit points and geometric normals (facing the incoming ray) of the rays that hit."""
    m = p != 0xFFFFFFFF
    o, d = rays[m, :3].astype(np.float64), rays[m, 3:6].astype(np.float64)
    pt = o + d * t[m, None]
    prim = p[m].astype(np.int64)
    n = np.zeros_like(pt)
    tri = prim < ps.n_tris
    P = ps.pos0.reshape(-1, 3, 3).astype(np.float64)[prim[tri]]
    n[tri] = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    sph = ~tri
    if sph.any():
        s = ps.spheres[prim[sph] - ps.n_tris]
        n[sph] = pt[sph] - s["center"]
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
    n *= -np.sign(np.einsum("ij,ij->i", n, d))[:, None]
    return pt, n


def offset(pt, n):
    return pt + n * (1e-5 * np.maximum(1.0, np.abs(pt).max(axis=1)))[:, None]


def bounce_rays(pt, n, rng):
    k = len(pt)
    u1, u2 = rng.random(k), rng.random(k)
    r, phi = np.sqrt(u1), 2 * np.pi * u2
    local = np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(0, 1 - u1))], 1)
    a = np.where(np.abs(n[:, :1]) > 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    s = np.cross(n, a)
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    tt = np.cross(n, s)
    d = local[:, :1] * s + local[:, 1:2] * tt + local[:, 2:] * n
    rays = np.zeros((k, 8), np.float32)
    rays[:, :3] = offset(pt, n)
    rays[:, 3:6] = d
    rays[:, 6] = 1e30
    return rays


def shadow_rays(ps, pt, n, rng):
    lights = ps.lights[ps.lights["type"] == LIGHT_TRIANGLE] if len(ps.lights) else ps.lights
    if not len(lights):
        return None
    k = len(pt)
    pick = lights["prim"][rng.integers(0, len(lights), k)].astype(np.int64)
    P = ps.pos0.reshape(-1, 3, 3).astype(np.float64)[pick]
    u1, u2 = rng.random(k), rng.random(k)
    su = np.sqrt(u1)
    q = P[:, 0] * (1 - su)[:, None] + P[:, 1] * (su * (1 - u2))[:, None] + P[:, 2] * (su * u2)[:, None]
    o = offset(pt, n)
    d = q - o
    dist = np.linalg.norm(d, axis=1)
    rays = np.zeros((k, 8), np.float32)
    rays[:, :3] = o
    rays[:, 3:6] = d / dist[:, None]
    rays[:, 6] = dist * (1 - 1e-4)
    return rays


def binned(rays, n=4):
    """The rays reordered by direction (a cube map of 6 n x n bins, stable: in each bin in
    their order before), the sort a wavefront tracer could do to make packets coherent."""
    d = rays[:, 3:6]
    a = np.abs(d)
    axis = np.argmax(a, axis=1)
    rows = np.arange(len(d))
    face = 2 * axis + (d[rows, axis] < 0)
    m = a[rows, axis]
    uv = np.stack([d[rows, (axis + 1) % 3], d[rows, (axis + 2) % 3]], 1) / m[:, None]
    cell = np.clip(((uv + 1) * 0.5 * n).astype(np.int64), 0, n - 1)
    key = (face * n + cell[:, 0]) * n + cell[:, 1]
    return np.ascontiguousarray(rays[np.argsort(key, kind="stable")])


def without_spheres(xml_path, tmp):
    """A copy of the scene file without its sphere shapes (Embree is given triangles only)."""
    with open(xml_path) as fh:
        xml = fh.read()
    while True:
        start = xml.find('<shape type="sphere"')
        if start < 0:
            break
        tag_end = xml.find(">", start)
        end = tag_end + 1 if xml[tag_end - 1] == "/" else xml.find("</shape>", start) + len("</shape>")
        xml = xml[:start] + xml[end:]
    out = os.path.join(tmp, "no_spheres_" + os.path.basename(xml_path))
    with open(out, "w") as fh:     # the scene's relative file names made absolute
        fh.write(xml.replace('value="meshes/', f'value="{os.path.dirname(os.path.abspath(xml_path))}/meshes/'))
    return out


def bench_scene(dev, scene, rng, embree_procs=0):
    fig = {"build": {}}
    tracers = {}
    for w in WIDTHS:
        t = time.perf_counter()
        ps = compile_scene(scene, bvh_width=w, device=dev)
        fig["build"][f"w{w}"] = round(time.perf_counter() - t, 3)
        tracers[w] = Tracer(dev, ps)
        fig["build"][f"w{w}_nodes"] = ps.stats["bvh_nodes"]
    for name, opts in PACKETS.items():
        tracers[name] = Tracer(dev, tracers[8].ps, opts, tracers[8].scene)
    fig["triangles"] = tracers[2].ps.n_tris
    cam = camera_rays(tracers[2].ps, rng, N_RAYS)
    buf = dev.buffer(cam)
    t, p, _ = tracers[2].trace(buf, len(cam), 0)
    pt, nrm = hit_frames(tracers[2].ps, cam, t, p)
    kinds = {"camera": (cam, 0), "bounce": (bounce_rays(pt, nrm, rng), 0)}
    sh = shadow_rays(tracers[2].ps, pt, nrm, rng)
    if sh is not None:
        kinds["shadow"] = (sh, 1)
    kinds["bounce_binned"] = (binned(kinds["bounce"][0]), 0)
    if sh is not None:   # next-event rays of the second path vertex: from the bounce rays' hits
        b = kinds["bounce"][0]
        buf = dev.buffer(b)
        t, p, _ = tracers[2].trace(buf, len(b), 0)
        pt2, nrm2 = hit_frames(tracers[2].ps, b, t, p)
        kinds["shadow_bounce"] = (shadow_rays(tracers[2].ps, pt2, nrm2, rng), 1)
    emb = None
    if embree_procs and tracers[2].ps.n_spheres == 0:
        ps = tracers[2].ps
        tris = ps.pos0.reshape(-1, 3, 3)[:ps.n_tris]
        emb_kinds = dict(kinds)
        for any_hit in (0, 1):     # the binding's floor: rays leaving the bounds, one per ray of a kind
            emb_kinds[f"floor{any_hit}"] = (miss_rays(tris, max(len(r) for r, _ in kinds.values())), any_hit)
        emb = embree_rays.EmbreeWorkers(tris, emb_kinds, embree_procs)
    for kind, (rays, any_hit) in kinds.items():
        buf = dev.buffer(rays)
        n = len(rays)
        names = WIDTHS + tuple(PACKETS)
        res = {w: [] for w in names}
        hits = {}
        for w in names:   # warm-up (and the hit counts, which must agree)
            _, p, _ = tracers[w].trace(buf, n, any_hit)
            hits[w] = float((p != 0xFFFFFFFF).mean())
        if emb:
            res["embree"], res["floor"] = [], []
            hits["embree"] = emb.trace(kind)[1] / n
            emb.trace(f"floor{any_hit}")
        for _ in range(REPS):
            for w in names:
                res[w] += tracers[w].trace(buf, n, any_hit)[2]
            if emb:
                res["embree"].append(emb.trace(kind)[0])
                # floor rays of this kind's count (the floor set is the largest kind's size)
                res["floor"].append(emb.trace(f"floor{any_hit}")[0] * n / len(emb_kinds[f"floor{any_hit}"][0]))
        f = {"rays": n, "hit_fraction": round(hits[2], 4)}
        for w in names:
            key = w if w in PACKETS else f"w{w}"
            f[key] = round(n / float(np.median(res[w])) / 1e6, 3)
            if abs(hits[w] - hits[2]) > 1e-3:
                f[f"{key}_hit_fraction"] = round(hits[w], 4)
        for w in PACKETS:
            f[f"ratio_{w}_over_w8"] = round(f[w] / f["w8"], 3)
        f["speedup_8_over_2"] = round(f["w8"] / f["w2"], 3)
        f["speedup_4_over_2"] = round(f["w4"] / f["w2"], 3)
        if emb:
            f["embree"] = round(n / float(np.median(res["embree"])) / 1e6, 3)
            f["embree_hit_fraction"] = round(hits["embree"], 4)
            f["ratio_w8_over_embree"] = round(f["w8"] / f["embree"], 3)
            net = float(np.median(np.array(res["embree"]) - np.array(res["floor"])))
            f["embree_binding_ns_per_ray"] = round(float(np.median(res["floor"])) / n * 1e9 * embree_procs, 1)
            if net > 0:
                f["embree_net"] = round(n / net / 1e6, 3)
                f["ratio_w8_over_embree_net"] = round(f["w8"] / f["embree_net"], 3)
        fig[kind] = f
        log(kind, f)
    if emb:
        emb.close()
    return fig


def main():
    dev = select_device()
    rng = np.random.default_rng(0)
    figures = {"reps": REPS}
    why = embree_rays.available() if EMBREE else "BENCH_EMBREE=0"
    procs = dev.info.compute_units if why is None else 0
    figures["embree"] = {"processes": procs} if why is None else {"unavailable": why}
    scene_path = default_scene_path()
    log("cbox ...")
    figures["cbox"] = bench_scene(dev, load_scene(scene_path), rng, procs)
    if not QUICK:
        from bench_path import _mesh_scene_xml
        with tempfile.TemporaryDirectory(prefix="mltcl_bench_") as tmp:
            log("ajar (without its sphere) ...")
            figures["ajar_triangles"] = bench_scene(
                dev, load_scene(without_spheres(os.path.join(REPO, "scenes", "ajar.xml"), tmp)), rng, procs)
            log("1.3M-triangle mesh ...")
            xml_path, _ = _mesh_scene_xml(scene_path, tmp, 8)
            figures["mesh_1m"] = bench_scene(dev, load_scene(xml_path), rng, procs)
    emit("traverse", figures, device=device_name(dev))


if __name__ == "__main__":
    main()
