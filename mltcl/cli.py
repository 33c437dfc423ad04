"""The ``mltcl`` command line: ``mltcl render``, ``mltcl info``, ``mltcl devices``.

    mltcl render [SCENE] -o OUT [--integrator NAME] [--spp N | --time S] ...
    mltcl render --resume CHECKPOINT [-o OUT] [--spp N | --time S]
    mltcl info SCENE [-D name=value ...]
    mltcl devices
    mltcl compare TEST REF [-o ERR.png]       (mltcl/metrics.py)
    mltcl plot STATS.json [-o FILE]           (mltcl/diagnostics.py)

Exit codes: 0 ok, 1 an mltcl error (bad scene, bad parameter, device, I/O), 2 a usage
error (argparse), 3 an internal error (a bug: rerun with MLTCL_DEBUG=1 for the
traceback), 130 interrupted (Ctrl-C; the partial image is still written), 143 / 129
stopped by SIGTERM / SIGHUP (handled like Ctrl-C: the partial image is still written).

Subcommands live in :data:`COMMANDS` (name -> (help, add_arguments, run)); other modules
can add theirs with :func:`register_command`, and a module ``mltcl.toy`` exposing
``register_cli(subparsers)`` is picked up automatically (its parsers must
``set_defaults(func=run)`` with ``run(args) -> int``).

The render flags of integrator settings (--spp, --max-depth, --chains, ...) come from the
integrators' SPECs, which mltcl/integrators/registry.py collects.
"""
from __future__ import annotations

import argparse
import ctypes
import importlib
import json
import math
import os
import sys
import traceback
import warnings
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from mltcl import __version__, cli_extras, cluster, prebuild
from mltcl.checkpoint import load as load_checkpoint
from mltcl.device.context import describe_devices
from mltcl.errors import ImageIOError, MltclError, SceneWarning
from mltcl.imageio import SUPPORTED_EXTENSIONS
from mltcl.integrators import registry
from mltcl.progress import Progress, si   # the progress callback (tqdm)
from mltcl.render import default_scene_path, render
from mltcl.scene.load import load_scene_to_render
from mltcl.scene.shapes import lean_trimesh
from mltcl.signals import stop_on_signals

PROG = "mltcl"
EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

#: name -> (help, add_arguments(parser), run(args) -> int)
COMMANDS: Dict[str, Tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]] = {}

#: modules that may contribute subcommands through ``register_cli(subparsers)``
PLUGIN_MODULES = ("mltcl.toy", "mltcl.metrics", "mltcl.diagnostics")


def register_command(name: str, help: str, add_arguments, run) -> None:
    """Register a subcommand: ``add_arguments(parser)`` fills its parser, ``run(args)``
    returns the exit code."""
    COMMANDS[name] = (help, add_arguments, run)


def _debug() -> bool:
    return os.environ.get("MLTCL_DEBUG", "").strip() not in ("", "0", "false", "no")


def _eprint(*a) -> None:
    print(*a, file=sys.stderr, flush=True)


# ----------------------------------------------------------------------------- arg types
def _define(s: str) -> Tuple[str, str]:
    name, sep, value = s.partition("=")
    name = name.strip()
    if not sep or not name or not (name[0].isalpha() or name[0] == "_") or \
            not all(c.isalnum() or c == "_" for c in name):
        raise argparse.ArgumentTypeError(f"expected name=value (e.g. -D spp=16), got {s!r}")
    return name, value


def _positive_float(s: str) -> float:
    try:
        v = float(s)
    except ValueError:
        v = float("nan")
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {s!r}")
    return v


def _add_defines(p: argparse.ArgumentParser) -> None:
    p.add_argument("-D", "--define", dest="defines", action="append", type=_define, default=[],
                   metavar="NAME=VALUE", help="set a scene parameter ($NAME in the XML); repeatable")


def _load(path: str, defines, integrator: Optional[str] = None) -> "object":
    """The scene at ``path``; ``integrator``: the one chosen for the render (None: the scene's,
    which must then be one mltcl can read)."""
    scene = load_scene_to_render(path, dict(defines or []), integrator)
    if scene.integrator_error is not None:
        raise scene.integrator_error
    return scene


# ----------------------------------------------------------------------------- formatting
def _plain(v):
    """numpy scalars/arrays -> Python values for JSON and image headers."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, (str, int, float, bool)) or v is None:
        return v
    return str(v)


def _json_safe(v):
    v = _plain(v)
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_json_safe(x) for x in v]
    return v


def _metadata(stats: dict, extra: dict) -> dict:
    """Image-header attributes: scalars as they are, lists and dicts (e.g. mmlt's per-length
    statistics) as JSON text."""
    meta = {}
    for k, v in list(stats.items()) + list(extra.items()):
        v = _plain(v)
        if isinstance(v, (bool, int, float, str)):
            meta[str(k)] = v
        elif isinstance(v, (list, tuple, dict)):
            meta[str(k)] = json.dumps(_json_safe(list(v) if isinstance(v, tuple) else v))
    return meta


# ----------------------------------------------------------------------------- devices
def _add_devices_args(p: argparse.ArgumentParser) -> None:
    pass


def _run_devices(args) -> int:
    print(describe_devices())
    return EXIT_OK


# ----------------------------------------------------------------------------- info
def _add_info_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", metavar="SCENE", help="Mitsuba 3 XML scene file")
    p.add_argument("--integrator", default=None, metavar="NAME",
                   help="the integrator a render would use: the scene's own <integrator> then only warns")
    _add_defines(p)


def _run_info(args) -> int:
    scene = _load(args.scene, args.defines, args.integrator)
    kinds: Dict[str, int] = {}
    for e in scene.emitters:
        kinds[e.kind] = kinds.get(e.kind, 0) + 1
    lo, hi = scene.bounds()
    cam = scene.camera
    d = scene.defaults
    fmt = lambda a: "(" + ", ".join(f"{x:.4g}" for x in a) + ")"  # noqa: E731
    normals: Dict[str, int] = {}
    for m in scene.meshes:
        normals[m.normals_from] = normals.get(m.normals_from, 0) + 1
    moving = sum(m.vertices_t1 is not None for m in scene.meshes) + \
        sum(s.center_t1 is not None for s in scene.spheres)
    lines = [
        f"scene:      {scene.path}",
        f"shapes:     {len(scene.meshes) + len(scene.spheres)} "
        f"({len(scene.meshes)} meshes, {len(scene.spheres)} spheres"
        + (f", {moving} moving" if moving else "") + ")",
        f"triangles:  {scene.n_triangles}",
        "normals:    " + (", ".join(f"{n} {NORMALS_FROM[k]}" for k, n in sorted(normals.items())) or "none"),
        f"bsdfs:      {len(scene.bsdfs)}",
        "emitters:   " + (", ".join(f"{n} {k}" for k, n in sorted(kinds.items())) or "none"),
        "bounds:     " + (f"{fmt(lo)} .. {fmt(hi)}" if np.all(np.isfinite(lo)) else "empty"),
        f"camera:     {cam.kind} {cam.width}x{cam.height}, fov {cam.fov_deg:.4g} deg ({cam.fov_axis}), "
        f"rfilter {cam.rfilter}"
        + (f", aperture {cam.aperture_radius:g} focus {cam.focus_distance:g}" if cam.kind == "thinlens" else "")
        + (f", shutter {cam.shutter_open:g}..{cam.shutter_close:g}" if cam.shutter_close > cam.shutter_open else ""),
        f"defaults:   integrator {d.integrator}, spp {d.spp}, max_depth {d.max_depth}, "
        f"rr_depth {d.rr_depth}" + (", hide_emitters" if d.hide_emitters else ""),
    ] + [("ignored:    " if i == 0 else "            ") + note.splitlines()[0]
         for i, note in enumerate(scene.ignored)]
    print("\n".join(lines))
    return EXIT_OK


# Mesh.normals_from -> how `info` says it
NORMALS_FROM = {"file": "from the file", "recomputed": "recomputed (smooth)",
                "flat": "flat (face_normals)", "shape": "of a built-in shape"}


# ----------------------------------------------------------------------------- render
def _add_render_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", metavar="SCENE", nargs="?", default=None,
                   help="Mitsuba 3 XML scene (default: the bundled Cornell box)")
    p.add_argument("-o", "--output", metavar="OUT", default=None,
                   help="output image (.exr, .png, .jpg, .hdr, .pfm); default <scene stem>.exr")
    p.add_argument("--integrator", default=None, metavar="NAME",
                   help=" or ".join(registry.INTEGRATORS) + " (default: the scene's integrator)")
    registry.add_common_cli_arguments(p, ("spp", "time", "max_depth", "rr_depth", "seed"))
    p.add_argument("--device", default=None, metavar="D",
                   help="OpenCL device: index or name substring (see `mltcl devices`; "
                        "default $MLTCL_DEVICE, else first GPU, else CPU)")
    _add_defines(p)
    p.add_argument("--checkpoint", metavar="FILE", default=None,
                   help="write the render's state to FILE every --checkpoint-every seconds and at the end")
    p.add_argument("--checkpoint-every", metavar="SECONDS", type=_positive_float, default=None,
                   help="seconds between checkpoints (default 60)")
    p.add_argument("--resume", metavar="FILE", default=None,
                   help="continue the render of checkpoint FILE (to --spp N in all, or for --time S more "
                        "seconds, else to its own budget); SCENE defaults to the checkpoint's")
    p.add_argument("--cluster", metavar="ADDRESS", default=None,
                   help="render on a Dask cluster (path/bdpt: sample units; pssmlt/mmlt: the bootstrap, "
                        "then blocks of chains): a scheduler address (tcp://HOST:PORT) or local:N (N worker "
                        "processes here); needs mltcl[cluster]")
    p.add_argument("--stats", action="store_true", help="also write the render statistics to OUT.json")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    registry.add_integrator_cli_arguments(p)
    # -- display output, AOVs, denoising, plots (mltcl/cli_extras.py)
    cli_extras.add_output_arguments(p)


def _check_output(out: str) -> None:
    """Fail before rendering if the output cannot be written."""
    ext = os.path.splitext(out)[1].lower()
    if ext not in SUPPORTED_EXTENSIONS:
        raise ImageIOError(f"cannot write image {out!r}: unsupported extension {ext or '(none)'!r}; "
                           f"supported: {', '.join(SUPPORTED_EXTENSIONS)}")
    folder = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(folder):
        raise ImageIOError(f"cannot write image {out!r}: directory {folder!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise ImageIOError(f"cannot write image {out!r}: directory {folder!r} is not writable")


def _write_outputs(args, out: str, result, scene_path: str, integrator: str) -> None:
    stats = dict(result.stats or {})
    extra = {"integrator": integrator, "seed": args.seed, "scene": scene_path,
             "mltcl_version": __version__, "Software": f"{PROG} {__version__}",
             **cli_extras.display_metadata(args, out)}
    if result.interrupted:
        extra["interrupted"] = True
        if result.stop_signal:
            extra["signal"] = result.stop_signal
    meta = _metadata(stats, {k: v for k, v in extra.items() if k not in stats})
    try:
        cli_extras.write_render_image(args, out, result, meta)
    except OSError as e:
        raise ImageIOError(f"cannot write image {out!r}: {e}") from e
    if args.stats:
        side = out + ".json"
        doc = _json_safe(dict(stats, **{k: v for k, v in extra.items() if k not in stats}))
        doc["output"] = out
        try:
            with open(side, "w", encoding="utf-8") as fh:
                json.dump(doc, fh, indent=2, sort_keys=True)
                fh.write("\n")
        except OSError as e:
            raise ImageIOError(f"cannot write statistics {side!r}: {e}") from e


def _summary(scene_path: str, integrator: str, result, progress: Progress, out: str) -> str:
    st = result.stats or {}
    secs = float(st.get("seconds", 0.0) or 0.0)
    spp = st.get("spp", st.get("mutations_per_pixel"))
    rate, unit = None, progress.unit
    for key, u in (("samples_per_s", "samples/s"), ("mutations_per_s", "mutations/s")):
        if isinstance(st.get(key), (int, float)) and not isinstance(st.get(key), bool):
            rate, unit = float(st[key]), u
            break
    if rate is None:
        rate = progress.rate
    dev = str(st.get("device", "?"))
    if isinstance(spp, float) and spp.is_integer():
        spp = int(spp)
    budget = (f"{spp:.4g} spp" if isinstance(spp, float) else f"{spp} spp") if spp is not None else "? spp"
    line = (f"{os.path.basename(scene_path)}: {integrator} {budget} in {secs:.3g} s "
            f"({si(rate)}{unit}) on {dev} -> {out}")
    if st.get("nonfinite_samples"):
        line += f"\n  {st['nonfinite_samples']} non-finite samples discarded"
    share = st.get("device_share") or []
    if len(share) > 1:
        key = "units" if "units" in share[0] else "chains"     # Metropolis chains over devices
        total = sum(d.get(key, 0) for d in share) or 1
        line += "".join(f"\n  {d['device']}: {d.get(key, 0)} {key} ({100 * d.get(key, 0) / total:.0f}%)"
                        + (f", failed: {d['error']}" if d.get("error") else "") for d in share)
    spec = registry.INTEGRATORS.get(integrator)
    if st.get("phase", "render") != "render":      # ended before the chains made a mutation
        how = "stopped" if st.get("interrupted") else "its time budget ended"
        return line + f"\n  {how} in its {st['phase']} phase, before the chains: the image of the samples so far"
    extra = spec.summary_lines(st) if spec is not None else ""
    if extra:
        line += "\n  " + extra
    return line


def _run_render(args) -> int:
    ck = None
    defines = args.defines
    if args.resume:
        ck = load_checkpoint(args.resume)
        if args.scene is None:
            args.scene = ck.header.get("scene")
            defines = defines or list(ck.header.get("params", {}).items())
        if args.checkpoint is None:
            args.checkpoint = args.resume       # a resumed render keeps its checkpoint up to date
    scene_path = args.scene if args.scene is not None else default_scene_path()
    out = args.output or (os.path.splitext(os.path.basename(scene_path))[0] + ".exr")
    _check_output(out)
    options = registry.cli_options(args)
    chosen = (ck.integrator if ck is not None else None) or args.integrator
    if args.cluster:
        return _load_and_render(args, scene_path, out, defines, chosen, options, ck)
    pre = prebuild.Prebuild(args.device, scene_path, dict(defines or []), chosen, options)
    try:   # devices opened and kernels built while the scene loads
        return _load_and_render(args, scene_path, out, defines, chosen, options, ck, pre)
    finally:
        pre.close()


def _load_and_render(args, scene_path, out, defines, chosen, options, ck, pre=None) -> int:
    scene = _load(scene_path, defines, chosen)
    if pre is not None:
        args.device = pre.devices()
    name = (ck.integrator if ck is not None else None) or args.integrator or scene.defaults.integrator or "path"
    registry.reject_foreign_options(name, options)
    args.resume_checkpoint = ck
    cli_extras.check_output_options(args, out, name)
    progress = Progress(enabled=not args.quiet)
    args.client = None
    if args.cluster:
        args.client = cluster.connect(args.cluster)
    try:
        with stop_on_signals() as caught:
            return _render_and_write(args, scene, scene_path, out, options, progress, caught)
    finally:
        if args.client is not None:
            cluster.close(args.client)


def _render_and_write(args, scene, scene_path, out, options, progress, caught) -> int:
    try:
        result = render(scene, integrator=args.integrator, spp=args.spp, time=args.time,
                        seed=args.seed, device=args.device, max_depth=args.max_depth,
                        rr_depth=args.rr_depth, progress=progress, return_result=True,
                        checkpoint=args.checkpoint, checkpoint_every=args.checkpoint_every,
                        resume=args.resume_checkpoint, client=args.client,
                        **cli_extras.render_options(args), **options)
    except KeyboardInterrupt as e:
        progress.close()
        written = getattr(e, "checkpoint", None)
        _eprint(f"{PROG}: {_stop_reason(caught)} before any samples were rendered; "
                + (f"no image, checkpoint written to {written} (--resume continues)" if written else "nothing written"))
        return caught.exit_code
    finally:
        progress.close()
    failure: Optional[BaseException] = result.error
    integrator = str((result.stats or {}).get("integrator") or args.integrator or scene.defaults.integrator)
    if result.image is None:
        if failure is not None:
            raise failure
        raise MltclError("the render produced no image")
    try:
        _write_outputs(args, out, result, scene_path, integrator)
    except KeyboardInterrupt:
        _eprint(f"{PROG}: interrupted while writing {out}")
        return caught.exit_code
    if failure is not None:
        _eprint(f"{PROG}: error: {failure}")
        _eprint(f"{PROG}: wrote the partial image to {out}")
        return EXIT_ERROR
    print(_summary(scene_path, integrator, result, progress, out), flush=True)
    cli_extras.after_render(args, result)
    if args.stats:
        print(f"statistics -> {out}.json", flush=True)
    if result.interrupted:
        _eprint(f"{PROG}: {_stop_reason(caught)}: wrote the partial image ({result.stats.get('spp', '?')} spp) to {out}")
        return caught.exit_code
    return EXIT_OK


def _stop_reason(caught) -> str:
    return f"stopped by {caught.signal}" if caught.signal else "interrupted"


register_command("render", "render a scene to an image", _add_render_args, _run_render)
register_command("info", "summarise a scene (shapes, triangles, emitters, camera)", _add_info_args, _run_info)
register_command("devices", "list the OpenCL devices", _add_devices_args, _run_devices)


# ----------------------------------------------------------------------------- main
class _Parser(argparse.ArgumentParser):
    """argparse that raises instead of exiting, so main() can return the code."""

    def exit(self, status=0, message=None):
        if message:
            self._print_message(message, sys.stderr)
        raise _ParserExit(status)


class _ParserExit(Exception):
    def __init__(self, status):
        super().__init__(status)
        self.status = status


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="mltcl: OpenCL Metropolis Light Transport renderer "
                                             "(Mitsuba 3 XML scenes).")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (help_text, add_args, run) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        add_args(p)
        p.set_defaults(func=run)
    for mod_name in PLUGIN_MODULES:
        try:
            mod = importlib.import_module(mod_name)
        except ModuleNotFoundError as e:
            if e.name != mod_name and _debug():
                _eprint(f"{PROG}: note: could not import {mod_name}: {e}")
            continue
        except Exception as e:  # a broken plugin must not break the other commands
            if _debug():
                _eprint(f"{PROG}: note: could not import {mod_name}: {e!r}")
            continue
        reg = getattr(mod, "register_cli", None)
        if callable(reg):
            reg(sub)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Scene warnings as ``mltcl: warning: ...``; other warnings as Python prints them."""
    if issubclass(category, SceneWarning):
        _eprint(f"{PROG}: warning: {message}")
    else:
        _eprint(warnings.formatwarning(message, category, filename, lineno, line).rstrip())


def main(argv: Optional[List[str]] = None) -> int:
    """Run the CLI; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except _ParserExit as e:
            return int(e.status or 0)
        func = getattr(args, "func", None)
        if func is None:
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        with warnings.catch_warnings():
            warnings.simplefilter("always", SceneWarning)
            warnings.showwarning = _show_warning
            code = func(args)
        return EXIT_OK if code is None else int(code)
    except KeyboardInterrupt:
        _eprint(f"\n{PROG}: interrupted")
        return EXIT_INTERRUPTED
    except MltclError as e:
        if _debug():
            traceback.print_exc()
        _eprint(f"{PROG}: error: {e}")
        return EXIT_ERROR
    except BrokenPipeError:
        try:  # stdout went away (e.g. `| head`): keep the interpreter's final flush quiet
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except Exception:
            pass
        return EXIT_ERROR
    except OSError as e:  # an input/output file problem, not a bug
        if _debug():
            traceback.print_exc()
        _eprint(f"{PROG}: error: {e}")
        return EXIT_ERROR
    except Exception as e:
        if _debug():
            traceback.print_exc()
        _eprint(f"{PROG}: internal error: {type(e).__name__}: {e}")
        if not _debug():
            _eprint(f"{PROG}: this is a bug; rerun with MLTCL_DEBUG=1 for the traceback")
        return EXIT_INTERNAL


def run() -> int:
    """The ``mltcl`` command's entry: :func:`main` in a process of its own, where trimesh,
    used only by the mesh loaders, is imported without scipy (mltcl.scene.shapes.lean_trimesh)
    numpy asks for no transparent huge pages (unless $NUMPY_MADVISE_HUGEPAGE says so) and
    its OpenBLAS runs in the calling thread (unless $OPENBLAS_NUM_THREADS says otherwise)."""
    lean_trimesh()
    _numpy_small_pages()
    blas_in_one_thread()
    malloc_keeps_freed_memory()
    return main()


def _numpy_small_pages() -> None:
    """numpy's madvise(MADV_HUGEPAGE) on large arrays off: where the kernel compacts memory
    for such regions on a page fault (Debian's transparent_hugepage/defrag = madvise), a
    million-triangle scene's compile spent 0.6 s of its 3 s in those stalls (docs/benchmarks.md)."""
    if "NUMPY_MADVISE_HUGEPAGE" in os.environ:
        return
    toggle = getattr(getattr(getattr(np, "_core", None), "multiarray", None), "_set_madvise_hugepage", None)
    if toggle is not None:
        toggle(False)


#: glibc's mallopt parameters (malloc.h)
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
#: the largest M_MMAP_THRESHOLD glibc takes on 64-bit systems (HEAP_MAX_SIZE / 2)
MMAP_THRESHOLD_MAX = 32 << 20


def malloc_keeps_freed_memory() -> None:
    """glibc's malloc keeps memory freed by the process for its next allocations: blocks
    up to 32 MiB come from the heap and the heap is not trimmed. Otherwise every large
    numpy temporary of a big scene's load and compile is a fresh mmap, a page fault per
    4 KiB (275 000 faults, 0.6 s of system time for a 1.3 M-triangle PLY's first spp).
    Without glibc (or where $MALLOC_MMAP_THRESHOLD_ / $GLIBC_TUNABLES say otherwise):
    nothing changes."""
    if any(k in os.environ for k in ("GLIBC_TUNABLES", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_")):
        return
    try:
        libc = ctypes.CDLL(None)
        mallopt = libc.mallopt
    except (OSError, AttributeError, TypeError):
        return
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD_MAX)
    mallopt(M_TRIM_THRESHOLD, 2 ** 31 - 1)


#: OpenBLAS' thread-count setters, by the symbol prefixes of its builds (numpy's wheels:
#: scipy_openblas with 64-bit ints; a system OpenBLAS: plain)
_BLAS_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
                 "openblas_set_num_threads64_", "openblas_set_num_threads")


def blas_in_one_thread() -> None:
    """numpy's OpenBLAS in one thread. The command's only matrix products are (N, 3) x (3, 3)
    transforms of mesh vertices, which OpenBLAS splits over its threads; those then spin
    waiting for work beside PoCL's and the prebuild thread (a 1.3 M-triangle PLY render's
    transform took 0.08-0.3 s instead of 0.03-0.05 s on a loaded 2-core CPU). The library is
    the one numpy loaded (found in /proc/self/maps, Linux); elsewhere nothing changes."""
    if "OPENBLAS_NUM_THREADS" in os.environ:
        return
    try:
        with open("/proc/self/maps") as fh:
            paths = {ln.split(None, 5)[5].strip() for ln in fh if "openblas" in ln.lower() and ln.count(" ") >= 5}
    except OSError:
        return
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        setter = next((getattr(lib, name) for name in _BLAS_SETTERS if hasattr(lib, name)), None)
        if setter is not None:
            setter.argtypes = [ctypes.c_int]
            setter.restype = None
            setter(1)


if __name__ == "__main__":
    sys.exit(run())
