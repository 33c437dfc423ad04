"""Host/kernel constants, declared once: enum codes, flags, RNG purposes, the primary-sample
layout, Metropolis counters and the splat record.

Each :class:`Group` maps host names to codes; ``generate_header()`` writes
``kernels/common/constants.h`` (``#define`` per member, included by common/portable.h), the
host reads the same objects (``LIGHT["point"]``, ``PSS_VERTEX.dims``, ``SPLAT.floats``).
tests/unit/test_constants.py checks that the header is fresh, that no other kernel file
defines one of these names, and that a device compiles the header to the host's values.

    python -m mltcl.device.generate     # rewrite every generated kernel header
"""
from __future__ import annotations

import os
from typing import Dict, Iterable, Iterator, Mapping, Sequence, Tuple, Union

import numpy as np

from mltcl.device.paths import KERNELS_DIR


class Group:
    """Named uint codes with a C prefix: member ``key`` is ``#define PREFIX_KEY valueu``.

    ``members``: a mapping key -> code, or a sequence of keys (codes 0, 1, 2, ...).
    """

    def __init__(self, prefix: str, members: Union[Mapping[str, int], Sequence[str]], doc: str,
                 hex: bool = False):
        self.prefix = prefix
        if isinstance(members, Mapping):
            self.codes: Dict[str, int] = {k: int(v) for k, v in members.items()}
        else:
            self.codes = {k: i for i, k in enumerate(members)}
        self.doc = doc
        self.hex = hex
        for k, v in self.codes.items():
            assert 0 <= v <= 0xFFFFFFFF, f"{prefix}{k}: {v} is not a uint"

    def __getitem__(self, key: str) -> int:
        return self.codes[key]

    def __contains__(self, key: str) -> bool:
        return key in self.codes

    def __iter__(self) -> Iterator[str]:
        return iter(self.codes)

    def __len__(self) -> int:
        return len(self.codes)

    @property
    def names(self) -> Tuple[str, ...]:
        """Keys in code order."""
        return tuple(sorted(self.codes, key=self.codes.__getitem__))

    def c_name(self, key: str) -> str:
        return self.prefix + key.upper()

    def c_defines(self) -> Iterable[Tuple[str, int]]:
        return ((self.c_name(k), v) for k, v in self.codes.items())

    def c_decl(self) -> str:
        lines = [f"/* {self.doc} */"]
        width = max(len(n) for n, _ in self.c_defines())
        for name, v in self.c_defines():
            lit = f"0x{v:08x}u" if self.hex else f"{v}u"
            lines.append(f"#define {name.ljust(width)} {lit}")
        return "\n".join(lines)


def fourcc(text: str) -> int:
    """'BOOT' -> 0x424F4F54: four ASCII letters as a big-endian uint (readable in a dump)."""
    assert len(text) == 4 and text.isascii()
    return int.from_bytes(text.encode("ascii"), "big")


class Record:
    """A flat float record the kernels write and the host reads as rows of ``floats``
    columns; a row whose first field is NaN is empty (``#define PREFIX_EMPTY NAN``)."""

    def __init__(self, prefix: str, fields: Sequence[str], doc: str, empty: bool = True):
        self.prefix, self.empty = prefix, empty
        self.fields = tuple(fields)
        self.offsets = Group(prefix, self.fields, doc)
        self.doc = doc

    def __getitem__(self, field: str) -> int:
        """The column of ``field``."""
        return self.offsets[field]

    @property
    def floats(self) -> int:
        return len(self.fields)

    @property
    def nbytes(self) -> int:
        return 4 * self.floats

    def rows(self, flat: np.ndarray) -> np.ndarray:
        return np.asarray(flat).reshape(-1, self.floats)

    def kept(self, flat: np.ndarray) -> np.ndarray:
        """The non-empty rows of a record buffer read back from the device."""
        rec = self.rows(flat)
        return rec[~np.isnan(rec[:, self.offsets[self.fields[0]]])]

    def cols(self, rows: np.ndarray, *names: str) -> np.ndarray:
        """Columns ``names`` (consecutive fields) of record rows: ``cols(rec, "x", "y")``."""
        i = [self.offsets[n] for n in names]
        assert i == list(range(i[0], i[0] + len(i))), f"{names} are not consecutive fields"
        return rows[:, i[0]:i[0] + len(i)]

    def film_rgb(self, rows: np.ndarray):
        """(film xy, rgb) of splat rows, as Film.add_samples / add_splats take them."""
        return self.cols(rows, "x", "y"), self.cols(rows, "r", "g", "b")

    def c_decl(self) -> str:
        n = self.prefix + "FLOATS"
        return (self.offsets.c_decl() + f"\n#define {n} {self.floats}u"
                + (f"\n#define {self.prefix}EMPTY NAN   /* in field {self.fields[0]}: an empty or dropped record */"
                   if self.empty else ""))


NULL = Group("", {"NULL_INDEX": 0xFFFFFFFF}, "no index (no texture, no light, no hit)", hex=True)

# ---- scene (mltcl/compile.py <-> kernels/geometry, kernels/scene)
PRIM_FLAGS = Group("MLT_", {"tri_has_normals": 1, "tri_has_uv": 2, "prim_moving": 4, "sphere_flip": 8},
                   "TriInfo.flags / Sphere.flags bits")
MAT_FLAGS = Group("MLT_MAT_", {"twosided": 1, "nonlinear": 2, "normalmap": 4}, "Material.flags bits")
MICROFACET = Group("MLT_MICROFACET_", ("beckmann", "ggx", "as"),
                   "Material.distribution (as: Mitsuba 0.6's Ashikhmin-Shirley, roughconductor in 0.6 files)")
TRANSPORT = Group("MLT_TRANSPORT_", ("radiance", "importance"),
                  "what a path carries (kernels/scene/bsdf.h bsdf_sample_mode, BDPT's two subpaths)")
LIGHT = Group("MLT_LIGHT_", ("triangle", "sphere", "point", "constant", "envmap", "spot", "directional"), "Light.type")
TEX = Group("MLT_TEX_", ("bitmap", "checker"), "Texture.type")
TEX_FILTER = Group("MLT_FILTER_", ("bilinear", "nearest"), "Texture.filter")
WRAP = Group("MLT_WRAP_", ("repeat", "clamp", "mirror"), "Texture.wrap")

# ---- randomness (mltcl/integrators/primary_sample.py <-> kernels/common/rng.h)
RNG_PURPOSE = Group("MLT_RNG_", {"path": fourcc("PATH"), "bootstrap": fourcc("BOOT"), "chain": fourcc("CHAI"),
                                  "bdpt": fourcc("BDPT"), "aov": fourcc("AOVS")},
                    "purposes mixed into rng_key(seed, purpose): path tracing, bootstrap and chains "
                    "never share numbers (ASCII 'PATH', 'BOOT', 'CHAI')", hex=True)
ENGINE_DIM = Group("MLT_DIM_", {"select": 0xFFFFFFF0, "accept": 0xFFFFFFF1},
                   "the Metropolis engine's own random dims (mutation choice, acceptance), never a target's",
                   hex=True)

# ---- primary sample space (mltcl/integrators/pssmlt.py <-> kernels/integrators/pss.h)
PSS_CAMERA = Group("PSS_", ("film_x", "film_y", "lens_u", "lens_v", "time"),
                   "primary-sample coordinates of the camera sample")
PSS_VERTEX = Group("PSS_V_", ("light_sel", "light_u", "light_v", "lobe", "bsdf_u", "bsdf_v", "rr"),
                   "per bounce b, offsets from PSS_VERTEX_BASE + PSS_VERTEX_DIMS * b")
PSS_LAYOUT = Group("PSS_", {"vertex_base": len(PSS_CAMERA), "vertex_dims": len(PSS_VERTEX)},
                   "where the per-bounce coordinates start, and how many each bounce has")

# ---- Metropolis engine (mltcl/integrators/primary_sample.py <-> kernels/mlt/engine.h): one counter
# table for every plug-in, per chain and mutation kind
MLT_COUNT = Group("MLT_COUNT_", ("proposed", "accepted", "not_applicable", "zero", "nonfinite"),
                  "per chain and kind: counter MLT_CSTRIDE * kind + MLT_COUNT_* (not_applicable: the kind "
                  "does not apply or made no state; zero: f(y) = 0, the non-finite ones too; nonfinite: f(y) "
                  "was not finite)")
MLT_COUNTERS = Group("MLT_", {"cstride": len(MLT_COUNT), "max_kinds": 4, "ncount": 4 * len(MLT_COUNT)},
                     "counters per kind, the most kinds a plug-in declares, counters per chain")
# kind 0 of every plug-in is "the rest": probability 1 - the others', it always applies
PSS_KIND = Group("PSS_KIND_", ("small", "large"),
                 "mutation kinds of the primary-sample plug-in (kernels/mlt/primary_sample.h)")
PATH_SPACE_KIND = Group("PATH_SPACE_KIND_", ("bidir", "lens", "caustic", "manifold"), "mutation kinds of path-space MLT")
PATH_SPACE_NKIND = Group("PATH_SPACE_", {"nkind": len(PATH_SPACE_KIND)}, "mutation kinds of path-space MLT: how many")
# ---- path-space MLT (mltcl/integrators/mlt.py <-> kernels/integrators/path_space_mutations.h, path_space.cl)
PATH_SPACE_DIM = Group("PATH_SPACE_DIM_", {"kind": 0, "del": 1, "add": 2, "split": 3, "lens_u": 4, "lens_v": 5, "film_x": 6,
                               "film_y": 7, "perturb_r": 8, "perturb_phi": 9, "time": 10, "vertex_base": 16,
                               "vertex_dims": 4},
                 "random dims of one mutation (rng(key, chain, iteration, dim)); generated vertex g reads "
                 "VERTEX_BASE + VERTEX_DIMS g + (0 lobe, 1-2 direction or point, 3 light selection)")

PATH_SPACE_BOOT = Group("PATH_SPACE_BOOT_", {"camera": 0x80000000},
                        "bootstrap sample index bit: a camera-pool sample (mltcl/integrators/mlt.py boot_camera): the "
                        "camera subpath of MMLT's sample of that index with its strategy s = 0 alone, MIS-weighted",
                        hex=True)

PATH_SPACE_CHECK_RECORD = Record("PATH_SPACE_CHECK_", ("i_mmlt", "weight", "strategy", "vertices", "film_x", "film_y", "specular"),
                                 "per bootstrap sample (kernel path_space_check): MMLT's I, the same recomputed from the path "
                                 "times g (the start weight; 0 for a path not the chains'), BDPT's s, the path's vertices, "
                                 "its film position (pixels), 1 if the path is E S+ L (path_space_split.h path_specular_only)",
                                 empty=False)

# ---- specular manifolds (kernels/integrators/manifold.h)
MANIFOLD = Group("MLT_MANIFOLD_", {"max": 4}, "interfaces a specular chain of manifold next-event estimation has "
                 "at most")
MANIFOLD_TEST = Record("MLT_MFTEST_", ("ok", "k", "J", "pdf_light", "sel", "t_r", "t_g", "t_b")
                       + tuple(f"p{i}{a}" for i in range(MANIFOLD["max"]) for a in "xyz"),
                       "per query of kernels/tests/manifold_test.cl: success, chain vertices, geometry term, "
                       "light-sampling area density, lobe probability, throughput, the vertices (MLT_MANIFOLD_MAX)",
                       empty=False)

# ---- film (every integrator -> mltcl/film.py)
SPLAT = Record("MLT_SPLAT_", ("x", "y", "r", "g", "b"),
               "splat record: film position (pixels) and rgb, written by common/splat.h")

# ---- first-hit AOVs (kernels/integrators/aov.cl -> mltcl/aov.py)
AOV_PIXEL = Group("MLT_AOV_", ("albedo_r", "albedo_g", "albedo_b", "normal_x", "normal_y", "normal_z", "depth"),
                  "per-pixel means of the first-hit AOVs, MLT_AOV_NFLOATS floats per pixel")
AOV_NFLOATS = Group("MLT_AOV_", {"nfloats": len(AOV_PIXEL)}, "floats per pixel of the AOV kernel")

GROUPS = [NULL, PRIM_FLAGS, MAT_FLAGS, MICROFACET, TRANSPORT, LIGHT, TEX, TEX_FILTER, WRAP, RNG_PURPOSE,
          ENGINE_DIM, PSS_CAMERA, PSS_VERTEX, PSS_LAYOUT, MLT_COUNT, MLT_COUNTERS, PSS_KIND, PATH_SPACE_KIND, PATH_SPACE_NKIND,
          PATH_SPACE_DIM, PATH_SPACE_BOOT, PATH_SPACE_CHECK_RECORD.offsets, SPLAT.offsets, AOV_PIXEL,
          AOV_NFLOATS, MANIFOLD, MANIFOLD_TEST.offsets]

RECORDS = (PATH_SPACE_CHECK_RECORD, SPLAT, MANIFOLD_TEST)

BANNER = "/* GENERATED by mltcl/device/constants.py (python -m mltcl.device.generate); do not edit. */\n"
HEADER = "common/constants.h"


def all_defines() -> Dict[str, int]:
    """C name -> value of every uint constant (names are unique across groups)."""
    out: Dict[str, int] = {}
    for g in GROUPS:
        for name, v in g.c_defines():
            assert name not in out, f"{name} declared twice"
            out[name] = v
    for r in RECORDS:
        out[r.prefix + "FLOATS"] = r.floats
    return out


def generate_header() -> str:
    all_defines()   # uniqueness
    parts = [BANNER, "#ifndef MLT_CONSTANTS_H\n#define MLT_CONSTANTS_H\n"]
    for g in GROUPS:
        record = next((r for r in RECORDS if g is r.offsets), None)
        parts.append((record or g).c_decl() + "\n")
    parts.append("#endif\n")
    return "\n".join(parts)


def header_path() -> str:
    return os.path.join(KERNELS_DIR, *HEADER.split("/"))
