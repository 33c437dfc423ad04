"""Makes docs/denoise.png (docs/output.md, "AOVs and denoising"): scenes/cbox-spheres.xml with the
path tracer at 4 spp, seed 0, before and after --denoise, next to the Mitsuba 3 reference
(tests/refs/cbox-spheres.exr), with each image's relMSE. Needs the [plot] and [denoise]
extras:  python docs/make_denoise_figure.py"""
import os

import mltcl
from mltcl.plots import pyplot, save
from mltcl.tonemap import display

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenes", "cbox-spheres.xml")
REF = os.path.join(ROOT, "tests", "refs", "cbox-spheres.exr")


def main():
    res = mltcl.render(SCENE, integrator="path", spp=4, seed=0, denoise=True, return_result=True)
    ref = mltcl.read_image(REF)
    panels = [("path, 4 spp", res.noisy), ("4 spp + --denoise", res.image), ("reference (Mitsuba 3)", ref)]
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(9.0, 3.3))
    for ax, (title, img) in zip(axes, panels):
        ax.imshow(display(img[:, :, :3]))
        rel = "" if img is ref else f"\nrelMSE {mltcl.compare(img, ref)['relmse']:.4f}"
        ax.set_title(title + rel, fontsize=9)
        ax.axis("off")
    fig.tight_layout()
    print(save(fig, os.path.join(ROOT, "docs", "denoise.png"), dpi=80))


if __name__ == "__main__":
    main()
