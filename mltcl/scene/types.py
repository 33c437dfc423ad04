"""Host scene model: plain dataclasses holding numpy arrays, produced by the Mitsuba XML
reader or the dict form (``load.py``), consumed by ``mltcl.compile``.

Conventions
-----------
* All geometry is in world space once the loader is done: meshes carry world-space
  vertices (their ``to_world`` already applied), spheres a world-space centre and radius.
* Colours are linear RGB triples (numpy float64, shape (3,)).
* ``Loc`` remembers where a value came from (file, line) so later stages can still point
  at the user's scene when something is wrong.
* Motion: a shape may carry ``motion`` = a world-space copy of its geometry at the end of
  the shutter (``vertices_t1`` / ``center_t1``); the geometry is linearly interpolated in
  normalised shutter time ``t`` in [0, 1].
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from . import integrator_settings
from .tables import IOR_TABLE


@dataclass(frozen=True)
class Loc:
    """Where a scene value was written: file path and 1-based line (0 when unknown)."""
    file: str = "<dict>"
    line: int = 0

    def __str__(self) -> str:
        return f"{self.file}:{self.line}" if self.line else self.file


# ----------------------------------------------------------------------------- textures
@dataclass
class Texture:
    """A reflectance texture. kind: 'bitmap' | 'checkerboard'.

    bitmap: ``data`` is linear float32 (H, W, 3), row 0 = top (v = 1 in Mitsuba's uv),
    ``filter_type`` 'bilinear' | 'nearest', ``wrap_mode`` 'repeat' | 'clamp' | 'mirror'.
    checkerboard: ``color0``, ``color1``.
    ``to_uv``: 3x3 affine uv transform (Mitsuba's ``to_uv``), identity by default.
    """
    kind: str
    data: Optional[np.ndarray] = None
    color0: np.ndarray = field(default_factory=lambda: np.array([0.4, 0.4, 0.4]))
    color1: np.ndarray = field(default_factory=lambda: np.array([0.2, 0.2, 0.2]))
    filter_type: str = "bilinear"
    wrap_mode: str = "repeat"
    to_uv: np.ndarray = field(default_factory=lambda: np.eye(3))
    loc: Loc = field(default_factory=Loc)


# A reflectance-like parameter: either a constant RGB or a Texture.
Spectrum = object  # np.ndarray (3,) | Texture


# ----------------------------------------------------------------------------- bsdfs
@dataclass
class Bsdf:
    """One BSDF. kind and the parameters that kind reads:

    diffuse:        reflectance
    dielectric:     int_ior, ext_ior, specular_reflectance, specular_transmittance
    conductor:      eta (3,), k (3,), specular_reflectance
    roughconductor: eta, k, specular_reflectance, distribution ('beckmann'|'ggx'), alpha, alpha_v
    other kinds:    see their plug-in module in ``bsdfs/``; ``params`` holds what no field names
    plastic:        diffuse_reflectance, specular_reflectance, int_ior, ext_ior, nonlinear
    ``twosided`` wraps any of them (Mitsuba's ``twosided``: the same BSDF on both faces),
    ``opacity`` too (Mitsuba's ``mask``; 0: ``null``).
    A ``None`` bsdf on a shape means Mitsuba's default: diffuse 0.5.
    """
    kind: str
    reflectance: Spectrum = None
    specular_reflectance: Spectrum = None
    specular_transmittance: Spectrum = None
    diffuse_reflectance: Spectrum = None
    int_ior: float = IOR_TABLE["bk7"]
    ext_ior: float = IOR_TABLE["air"]
    eta: np.ndarray = None
    k: np.ndarray = None
    distribution: str = "beckmann"
    alpha: float = 0.1            # or a Texture (its red channel; isotropic)
    alpha_v: float = None         # anisotropic roughness along v (None: alpha)
    nonlinear: bool = False
    twosided: bool = False
    opacity: object = 1.0         # Mitsuba's mask around it: a number or a Texture
    params: dict = field(default_factory=dict)
    id: str = ""
    loc: Loc = field(default_factory=Loc)


# ----------------------------------------------------------------------------- emitters
@dataclass
class Emitter:
    """kind: 'area' | 'point' | 'spot' | 'directional' | 'constant' | 'envmap'.

    area:     radiance (3,) (attached to exactly one shape, which points back at it)
    point:    intensity (3,), position (3,)
    spot:     intensity (3,), position (3,), to_world (its axis: local +z), cutoff_angle and
              beam_width (degrees)
    directional: irradiance (3,), direction (3,): the unit direction the light travels in
    constant: radiance (3,)
    envmap:   data float32 (H, W, 3) linear lat-long (Mitsuba convention), scale, to_world 4x4
    """
    kind: str
    radiance: np.ndarray = None
    intensity: np.ndarray = None
    position: np.ndarray = None
    data: Optional[np.ndarray] = None
    scale: float = 1.0
    to_world: np.ndarray = field(default_factory=lambda: np.eye(4))
    irradiance: np.ndarray = None
    direction: np.ndarray = None
    cutoff_angle: float = 20.0
    beam_width: float = 15.0
    sampling_weight: float = 1.0     # relative probability of being picked by light sampling
    loc: Loc = field(default_factory=Loc)


# ----------------------------------------------------------------------------- shapes
@dataclass
class Mesh:
    """A triangle mesh in world space.

    vertices (V,3) float64, faces (F,3) int64, normals (V,3) or None (flat shading),
    uvs (V,2) or None. ``normals_from``: where the normals came from: "file" (the mesh
    file's), "recomputed" (the file had none: Mitsuba 3's smooth normals), "flat"
    (face_normals) or "shape" (a built-in shape's). ``vertices_t1`` (V,3): positions at shutter close for moving meshes.
    ``bsdf``/``emitter`` are indices into Scene.bsdfs / Scene.emitters (emitter may be None).
    """
    name: str
    vertices: np.ndarray
    faces: np.ndarray
    normals: Optional[np.ndarray] = None
    uvs: Optional[np.ndarray] = None
    bsdf: int = 0
    emitter: Optional[int] = None
    vertices_t1: Optional[np.ndarray] = None
    normals_from: str = "shape"
    loc: Loc = field(default_factory=Loc)


@dataclass
class Sphere:
    """An analytic sphere in world space (``center_t1`` set when it moves)."""
    name: str
    center: np.ndarray
    radius: float
    bsdf: int = 0
    emitter: Optional[int] = None
    flip_normals: bool = False
    center_t1: Optional[np.ndarray] = None
    loc: Loc = field(default_factory=Loc)


# ----------------------------------------------------------------------------- sensor
@dataclass
class Camera:
    """perspective / thinlens sensor with its film and sampler settings.

    to_world: 4x4 camera-to-world (Mitsuba: camera looks down +z, +y up, +x left on the
    image, i.e. the image x axis runs along -x of the camera frame).
    fov_deg/fov_axis as in Mitsuba ('x', 'y', 'diagonal', 'smaller', 'larger').
    rfilter: 'box' | 'tent' | 'gaussian' with rfilter_radius (tent, default 1) or
    rfilter_stddev (gaussian, default 0.5; Mitsuba's radius is 4 stddev).
    """
    kind: str = "perspective"
    to_world: np.ndarray = field(default_factory=lambda: np.eye(4))
    fov_deg: float = 39.3077
    fov_axis: str = "x"
    near_clip: float = 0.01
    far_clip: float = 10000.0
    aperture_radius: float = 0.0
    focus_distance: float = 0.0
    width: int = 768
    height: int = 576
    rfilter: str = "gaussian"
    rfilter_radius: float = 1.0
    rfilter_stddev: float = 0.5
    shutter_open: float = 0.0
    shutter_close: float = 0.0
    loc: Loc = field(default_factory=Loc)


@dataclass
class RenderDefaults:
    """Values the scene file gives as defaults for a render: the sampler's sample_count, the
    <integrator> type and the properties it sets (``options``, checked against the
    integrator's declared settings, its SPEC, which mltcl/integrators/registry.py collects and
    hands to integrator_settings.py with every default)."""
    integrator: str = "path"
    spp: int = 4
    options: Dict[str, Any] = field(default_factory=dict)

    def setting(self, name: str):
        """The scene's value of an integrator setting, else the declared default."""
        if name in self.options:
            return self.options[name]
        return integrator_settings.default(self.integrator, name)

    max_depth = property(lambda self: self.setting("max_depth"))
    rr_depth = property(lambda self: self.setting("rr_depth"))
    hide_emitters = property(lambda self: self.setting("hide_emitters"))


@dataclass
class Scene:
    camera: Camera
    meshes: List[Mesh] = field(default_factory=list)
    spheres: List[Sphere] = field(default_factory=list)
    bsdfs: List[Bsdf] = field(default_factory=list)
    emitters: List[Emitter] = field(default_factory=list)
    defaults: RenderDefaults = field(default_factory=RenderDefaults)
    path: str = "<dict>"
    #: what the file gives that mltcl accepts and ignores, one "file:line: what" each
    ignored: List[str] = field(default_factory=list)
    #: the SceneError of an <integrator> that could not be read, loaded without a chosen
    #: integrator: a render that chooses one skips it with a warning, one that does not
    #: raises it (loader.skip_integrator)
    integrator_error: Optional[Exception] = None

    # -- summaries used by `mltcl info`
    @property
    def n_triangles(self) -> int:
        return int(sum(len(m.faces) for m in self.meshes))

    def bounds(self):
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        for m in self.meshes:
            for v in (m.vertices, m.vertices_t1):
                if v is not None and len(v):
                    lo = np.minimum(lo, v.min(0))
                    hi = np.maximum(hi, v.max(0))
        for s in self.spheres:
            for c in (s.center, s.center_t1):
                if c is not None:
                    lo = np.minimum(lo, c - s.radius)
                    hi = np.maximum(hi, c + s.radius)
        return lo, hi
