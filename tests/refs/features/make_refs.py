#!/usr/bin/env python3
"""Render the Mitsuba 3 references of the image tests' small scenes (llvm_ad_rgb, path
tracer as set in each scene):

  --set features  tests/data/scenes/features/*.xml -> tests/refs/features/<scene>.exr
  --set meshes    tests/data/scenes/meshes/*.xml   -> tests/refs/meshes/<scene>.exr, plus
                  <scene>.mask.npy: the pixels every one of 4x4 camera rays (traced by
                  Mitsuba) sees the shape with id "lumpy" through (the mesh region)

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \
        python tests/refs/features/make_refs.py [--set meshes] [--spp 16384] [--noise-spp 256] [scene ...]

--noise-spp N also renders an independent N-spp Mitsuba image per scene and prints its
relMSE against the reference (overall, and in the mask where there is one): the noise
floor the image tests' relMSE bounds are set from. The image tests do not need Mitsuba."""
import argparse
import glob
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SETS = {
    "features": (os.path.join(HERE, "..", "..", "data", "scenes", "features"), HERE, None),
    "meshes": (os.path.join(HERE, "..", "..", "data", "scenes", "meshes"),
               os.path.join(HERE, "..", "meshes"), "lumpy"),
}


def relmse(x, r):
    return (x - r) ** 2 / (r * r + 1e-2)


def shape_mask(mi, scene, shape_id, sub=4):
    """Pixels whose sub x sub stratified camera rays all hit the shape with id shape_id."""
    sensor = scene.sensors()[0]
    w, h = sensor.film().crop_size()
    target = [s for s in scene.shapes() if s.id() == shape_id][0]
    j, i, sy, sx = np.meshgrid(np.arange(h), np.arange(w), np.arange(sub), np.arange(sub), indexing="ij")
    film = mi.Point2f(((i + (sx + 0.5) / sub) / w).ravel().astype(np.float32),
                      ((j + (sy + 0.5) / sub) / h).ravel().astype(np.float32))
    ray, _ = sensor.sample_ray(0.0, 0.5, film, mi.Point2f(0.5, 0.5))
    hit = np.array(scene.ray_intersect(ray).shape == mi.ShapePtr(target))
    return hit.reshape(h, w, sub * sub).all(-1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--set", choices=sorted(SETS), default="features")
    ap.add_argument("--spp", type=int, default=16384)
    ap.add_argument("--noise-spp", type=int, default=0)
    ap.add_argument("scenes", nargs="*")
    a = ap.parse_args()
    scenes_dir, out_dir, mask_id = SETS[a.set]
    os.makedirs(out_dir, exist_ok=True)
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    names = a.scenes or sorted(os.path.splitext(os.path.basename(p))[0]
                               for p in glob.glob(os.path.join(scenes_dir, "*.xml")))
    names = [n for n in names if n != "room"]   # the meshes set's shared include
    for name in names:
        scene = mi.load_file(os.path.join(scenes_dir, name + ".xml"))
        per = min(a.spp, 2048)
        acc = None
        for i in range((a.spp + per - 1) // per):
            img = np.array(mi.render(scene, spp=per, seed=1 + i), np.float64)[..., :3]
            acc = img if acc is None else acc + img
        ref = (acc / ((a.spp + per - 1) // per)).astype(np.float32)
        mi.Bitmap(ref).write(os.path.join(out_dir, name + ".exr"))
        msg = f"{name}: {ref.shape[1]}x{ref.shape[0]}, {a.spp} spp, mean {ref.mean():.5f}"
        mask = None
        if mask_id:
            mask = shape_mask(mi, scene, mask_id)
            np.save(os.path.join(out_dir, name + ".mask.npy"), mask)
            msg += f", mask {int(mask.sum())} px"
        if a.noise_spp:
            x = np.array(mi.render(scene, spp=a.noise_spp, seed=100003), np.float64)[..., :3]
            e = relmse(x, ref)
            msg += f"; Mitsuba {a.noise_spp} spp: relMSE {e.mean():.5f}, bias {x.mean() / ref.mean() - 1:+.5f}"
            if mask is not None:
                msg += (f"; in the mask relMSE {e[mask].mean():.5f}, "
                        f"bias {x[mask].mean() / ref[mask].mean() - 1:+.5f}")
        print(msg, flush=True)


if __name__ == "__main__":
    main()
