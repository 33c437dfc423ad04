"""Toy integrands run through the real Metropolis engine (kernels/integrators/toy.cl +
mlt/primary_sample.h), with no scene, to show what the method predicts:

* ``run_1d``: f(x) = (x - 0.5)^2 on [0, 1] with (i) the symmetric random walk only,
  (ii) independent samples only, (iii) their mixture. Chains start on the left half; the
  walk stays there, the mixture matches f / int f (chi-square of the final states).
* ``run_image``: an image function L(x, y, t) over [0, W] x [0, H] x [0, 1] (an OpenCL C
  expression, or a built-in such as a bright disk moving across a dim background), with the
  mutations "new (x, y, t)" and "x, y +- 8 px, t +- 0.01"; pixel_j = b (W H / N) sum h_j,
  compared with a midpoint quadrature of the same expression.

CLI: ``mltcl toy 1d -o plot.png`` (the plot needs the ``[plot]`` extra: matplotlib) and
``mltcl toy image -o image.png``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict

import numpy as np
import pyopencl as cl

from mltcl.device import select_device
from mltcl.device.constants import SPLAT
from mltcl.device.kernel_args import TOY1D_QUADRATURE, TOY_QUADRATURE, TOY_TARGET
from mltcl.errors import ParameterError
from mltcl.integrators.primary_sample import PrimarySampleChains, check_p_large, check_positive_int
from mltcl.film import Film
from mltcl.imageio import write_image
from mltcl.plots import plot_toy_1d, pyplot
from mltcl.stats import chi2_test

ENTRY = "integrators/toy.cl"
TARGET_1D = "(x - 0.5f) * (x - 0.5f)"
MODES_1D = {"walk": 0.0, "independent": 1.0, "mixture": 0.3}

BUILTINS = {
    # a bright disk moving left to right over the shutter, on a dim background
    "moving_disk": "0.05f + 4.0f * (hypot(x - (0.2f + 0.6f * t) * W, y - 0.5f * H) < 0.12f * H ? 1.0f : 0.0f)",
    # smooth rings plus a dim linear gradient
    "rings": "0.1f + 0.1f * x / W + 0.5f * (1.0f + cos(0.25f * hypot(x - 0.5f * W, y - 0.5f * H)))",
    # a small, very bright static spot: hard for independent sampling, easy for MLT
    "spot": "0.02f + 200.0f * exp(-((x - 0.7f * W) * (x - 0.7f * W) + (y - 0.3f * H) * (y - 0.3f * H)) / (2.0f * 9.0f))",
}


def _program(device, defines: Dict[str, object], prefix: str):
    return device.build([ENTRY], defines, prefix=prefix)


def _check_expr(expr: str, what: str) -> str:
    if not isinstance(expr, str) or not expr.strip():
        raise ParameterError(f"{what} must be a non-empty OpenCL C expression")
    if any(c in expr for c in ";{}#\n"):
        raise ParameterError(f"{what} must be a single expression (no ';', braces, '#' or newlines): {expr!r}")
    return expr


# ----------------------------------------------------------------------------- 1D
@dataclass
class Toy1DResult:
    bins: int
    target: np.ndarray                     # normalised f / int f per bin (bin averages)
    modes: Dict[str, Dict[str, object]] = field(default_factory=dict)


def run_1d(chains: int = 4096, iterations: int = 256, bins: int = 51, step: float = 0.05,
           seed: int = 0, device=None, modes=("walk", "independent", "mixture"),
           start: str = "left", expr: str = TARGET_1D) -> Toy1DResult:
    """Run the 1D toy for each mode; chains start on the left half (x < 0.5) by default
    ('any' starts them from the bootstrap distribution, i.e. already in equilibrium)."""
    chains = check_positive_int("chains", chains)
    iterations = check_positive_int("iterations", iterations)
    bins = check_positive_int("bins", bins)
    if not (isinstance(step, (int, float)) and 0 < step <= 0.5):
        raise ParameterError(f"step must be in (0, 0.5], got {step!r}")
    if start not in ("left", "any"):
        raise ParameterError(f"start must be 'left' or 'any', got {start!r}")
    dev = device if hasattr(device, "queue") else select_device(device)
    prg = _program(dev, {"MLT_TOY_1D": 1}, f"#define MLT_TOY_EXPR_1D(x) ({_check_expr(expr, 'expr')})\n")
    edges = np.linspace(0.0, 1.0, bins + 1)
    res = Toy1DResult(bins=bins, target=np.zeros(bins))
    for mode in modes:
        if mode not in MODES_1D:
            raise ParameterError(f"unknown 1D mode {mode!r}; modes: {', '.join(MODES_1D)}")
        p_large = MODES_1D[mode]
        eng = PrimarySampleChains(dev, prg, TOY_TARGET.bind(toy_w=bins, toy_h=1), 1, np.array([[-1.0, step]], np.float32),
                        chains, seed)
        boot = eng.bootstrap(max(16 * chains, 1 << 16))
        eng.init_chains()
        if start == "left":
            x0 = eng.chain_u()[:, 0]
            left = eng.boot_index[x0 < 0.5]
            if len(left) == 0:
                raise ParameterError("no bootstrap sample on the left half")
            eng.init_chains(np.resize(left, chains))
        film = Film(bins, 1, "box")
        rec = eng.run(iterations, p_large)
        film.add_splats(*SPLAT.film_rgb(rec))
        x_final = eng.chain_u()[:, 0]
        counts = np.histogram(x_final, bins=edges)[0].astype(np.float64)
        # estimate of f averaged per bin: pixel_j = b (W H / N) sum h_j (b is in the masses)
        f_bins = film.develop_splat(bins / eng.stats.mutations)[0, :, 0]
        eng.counters()
        if not res.target.any():
            fb = np.empty(bins, np.float32)
            buf = dev.empty(fb.nbytes)
            dev.launch(cl.Kernel(prg, TOY1D_QUADRATURE.name), bins,
                       *TOY1D_QUADRATURE.bind(bins=bins, n_sub=256, out=buf))
            cl.enqueue_copy(dev.queue, fb, buf).wait()
            res.target = fb.astype(np.float64) / fb.mean()    # density of f / int f, per unit x
        p_bins = res.target / res.target.sum()
        p, stat, dof, _ = chi2_test(counts, p_bins * counts.sum())
        res.modes[mode] = {
            "p_large": p_large, "b": boot.b, "b_se": boot.b_se,
            "final_hist": counts, "final_density": counts / counts.sum() * bins,
            "fraction_right": float((x_final >= 0.5).mean()),
            "chi2": stat, "dof": dof, "p_value": p,
            "f_estimate": f_bins, "stats": eng.stats.as_dict(),
        }
    return res


# ----------------------------------------------------------------------------- image
@dataclass
class ToyImageResult:
    image: np.ndarray          # Metropolis estimate, H x W x 3
    reference: np.ndarray      # quadrature, H x W x 3
    stats: Dict[str, object]


def run_image(expr: str = "moving_disk", width: int = 128, height: int = 96,
              mutations_per_pixel: int = 64, chains: int = 4096, p_large: float = 0.3,
              pixel_step: float = 8.0, time_step: float = 0.01, seed: int = 0,
              device=None, quadrature: int = 8) -> ToyImageResult:
    width = check_positive_int("width", width)
    height = check_positive_int("height", height)
    mpp = check_positive_int("mutations_per_pixel", mutations_per_pixel)
    chains = check_positive_int("chains", chains)
    p_large = check_p_large(p_large)
    for name, v in (("pixel_step", pixel_step), ("time_step", time_step)):
        if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
            raise ParameterError(f"{name} must be a positive number, got {v!r}")
    name = expr
    expr = BUILTINS.get(expr, expr)
    _check_expr(expr, "expr")
    dev = device if hasattr(device, "queue") else select_device(device)
    prg = _program(dev, {"MLT_TOY_IMAGE": 1}, f"#define MLT_TOY_EXPR(x, y, t, W, H) ({expr})\n")
    steps = np.array([[0.0, pixel_step / width], [0.0, pixel_step / height], [0.0, time_step]], np.float32)
    eng = PrimarySampleChains(dev, prg, TOY_TARGET.bind(toy_w=width, toy_h=height), 3, steps, chains, seed)
    boot = eng.bootstrap(max(16 * chains, 1 << 16))
    eng.init_chains()
    film = Film(width, height, "box")
    total = mpp * width * height
    while eng.stats.mutations < total:
        n_iter = int(max(1, min(256, -(-(total - eng.stats.mutations) // chains))))
        rec = eng.run(n_iter, p_large)
        film.add_splats(*SPLAT.film_rgb(rec))
    img = film.develop_splat(width * height / eng.stats.mutations)
    ref = np.empty(width * height, np.float32)
    buf = dev.empty(ref.nbytes)
    k = cl.Kernel(prg, TOY_QUADRATURE.name)
    dev.launch(k, width * height, *TOY_QUADRATURE.bind(w=width, h=height, n_sub=quadrature,
                                                       n_t=4 * quadrature, out=buf))
    cl.enqueue_copy(dev.queue, ref, buf).wait()
    ref3 = np.repeat(ref.reshape(height, width, 1), 3, axis=2)
    eng.counters()
    rel = float(np.mean((img - ref3) ** 2 / (ref3 ** 2 + 1e-2)))
    stats = {"expr": name, "b": boot.b, "b_se": boot.b_se, "integral_quadrature": float(ref.mean()),
             "relmse": rel, "mean_ratio": float(img.mean() / ref3.mean()), **eng.stats.as_dict()}
    return ToyImageResult(img, ref3, stats)


# ----------------------------------------------------------------------------- plots
def plot_1d(res: Toy1DResult, path: str) -> str:
    """The final chain states of each mode against f / int f, through matplotlib (the
    ``[plot]`` extra): see :func:`mltcl.plots.plot_toy_1d`."""
    return plot_toy_1d(res, path)


def image_strip(res: ToyImageResult) -> np.ndarray:
    """Metropolis estimate | quadrature side by side (linear)."""
    h = res.image.shape[0]
    gap = np.zeros((h, 4, 3), np.float32)
    return np.concatenate([res.image, gap, res.reference], axis=1)


# ----------------------------------------------------------------------------- CLI
def register_cli(subparsers):
    p = subparsers.add_parser("toy", help="toy integrands through the Metropolis engine")
    sub = p.add_subparsers(dest="toy", required=True)
    a = sub.add_parser("1d", help="f(x) = (x - 0.5)^2: random walk vs independent vs mixture")
    a.add_argument("-o", "--output", default="toy1d.png")
    a.add_argument("--chains", type=int, default=4096)
    a.add_argument("--iterations", type=int, default=256)
    a.add_argument("--bins", type=int, default=51)
    a.add_argument("--step", type=float, default=0.05, help="random-walk half range")
    a.add_argument("--start", choices=("left", "any"), default="left")
    a.add_argument("--seed", type=int, default=0)
    a.add_argument("--device", default=None)
    a.set_defaults(func=_cli_1d)
    b = sub.add_parser("image", help="image function L(x, y, t) with motion (built-in or OpenCL C expression)")
    b.add_argument("-o", "--output", default="toy_image.png")
    b.add_argument("--expr", default="moving_disk",
                   help=f"built-in ({', '.join(BUILTINS)}) or an OpenCL C expression in x, y (pixels), t, W, H")
    b.add_argument("--width", type=int, default=128)
    b.add_argument("--height", type=int, default=96)
    b.add_argument("--mpp", type=int, default=64, help="mutations per pixel")
    b.add_argument("--chains", type=int, default=4096)
    b.add_argument("--p-large", type=float, default=0.3)
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--device", default=None)
    b.set_defaults(func=_cli_image)
    return p


def _cli_1d(args) -> int:
    pyplot()                 # the plot needs matplotlib: say so before running the toy
    res = run_1d(chains=args.chains, iterations=args.iterations, bins=args.bins, step=args.step,
                 seed=args.seed, device=args.device, start=args.start)
    plot_1d(res, args.output)
    for mode, m in res.modes.items():
        print(f"{mode:12s} p_large={m['p_large']:.1f}  final states right of 0.5: {m['fraction_right']:.3f}"
              f"  chi2={m['chi2']:.1f} (dof {m['dof']}, p={m['p_value']:.3g})"
              f"  acceptance={m['stats']['acceptance']:.3f}")
    print(f"-> {args.output}")
    return 0


def _cli_image(args) -> int:
    res = run_image(expr=args.expr, width=args.width, height=args.height, mutations_per_pixel=args.mpp,
                    chains=args.chains, p_large=args.p_large, seed=args.seed, device=args.device)
    write_image(args.output, image_strip(res))
    s = res.stats
    print(f"image toy {s['expr']}: b = {s['b']:.5g} +- {s['b_se']:.2g} (quadrature {s['integral_quadrature']:.5g}),"
          f" mean ratio {s['mean_ratio']:.4f}, relMSE {s['relmse']:.4g}, acceptance {s['acceptance']:.3f}")
    print(f"-> {args.output} (left: Metropolis, right: quadrature)")
    return 0
