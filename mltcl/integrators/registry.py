"""The integrator registry: every integrator's settings and statistics, declared once.

An :class:`IntegratorSpec` names its run function (``"module:function"``, imported only when
it renders), its :class:`Setting` s and its :class:`Stat` s. Everything else reads them:

* ``mltcl.render(**kw)``: the keywords it accepts, their defaults and their checks
  (:func:`resolve`, which also merges the scene file's ``<integrator>`` properties);
* the ``<integrator type=...>`` element of a scene: importing this module hands the scene
  layer's table (mltcl/scene/integrator_settings.py, which mltcl/scene/build_integrator.py
  reads) every integrator's settings, so that the scene layer imports no integrator code;
* ``mltcl render`` flags (:func:`add_cli_arguments` / :func:`cli_options`, mltcl/cli.py);
* the statistics in the EXR header and in ``--stats`` (:func:`check_stats`): each
  integrator returns exactly its declared stats, plus the shared ones.

This module imports no device code beyond the pure declarations in mltcl/device/constants.py.

Adding an integrator: write ``mltcl/integrators/<name>.py`` with
``run_<name>(ctx, settings, progress) -> RenderResult`` and add one entry to
:data:`INTEGRATORS` (see docs/developers.md, "Adding an integrator").
"""
from __future__ import annotations

import argparse
import importlib
import math
from dataclasses import dataclass, field, make_dataclass, replace
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from mltcl.errors import ParameterError
from mltcl.scene import integrator_settings

UNBOUNDED_DEPTH = 0xFFFFFFFF   # the kernels' max_depth for -1 (unbounded)


# ============================================================================ settings
@dataclass(frozen=True)
class Setting:
    """One integrator setting: the Python keyword, the XML property and the settings
    attribute are all ``name``; the CLI flag is ``--name-with-dashes`` unless ``flag`` says
    otherwise (None: no flag). ``None`` as a value means "not given" (``default=None``: the
    integrator chooses, e.g. from the device)."""
    name: str
    type: type                          # int, float, bool or str
    default: Any
    help: str
    minimum: Optional[float] = None     # allowed range (inclusive unless open_minimum)
    maximum: Optional[float] = None
    open_minimum: bool = False          # value > minimum
    special: Tuple[Any, ...] = ()       # allowed besides the range (max_depth: -1); a str setting: the choices
    must: str = ""                      # the range in words, for messages
    flag: Optional[str] = ""            # "" -> derived from name
    metavar: str = "N"
    xml: bool = True                    # an <integrator> property
    exclusive: str = ""                 # CLI flags in one mutually exclusive group (spp | time)
    int_base: int = 10                  # 0: the CLI also takes 0x.. (seed)

    @property
    def cli_flag(self) -> Optional[str]:
        if self.flag is None:
            return None
        return self.flag or "--" + self.name.replace("_", "-")

    def problem(self, v: Any) -> Optional[str]:
        """None if v is allowed, else what it must be."""
        if v is None:
            return None if self.default is None else f"{self.name} is required"
        if self.type is bool:
            return None if isinstance(v, (bool, np.bool_)) else "must be true or false"
        if self.type is str:
            ok = isinstance(v, str) and v and (not self.special or v in self.special)
            return None if ok else f"must be {self.must or 'a non-empty string'}"
        numeric = (int, np.integer) if self.type is int else (int, float, np.integer, np.floating)
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, numeric):
            return f"must be {self.must}"
        if v in self.special:
            return None
        fv = float(v)
        if not math.isfinite(fv):
            return f"must be {self.must}"
        if self.minimum is not None and (fv <= self.minimum if self.open_minimum else fv < self.minimum):
            return f"must be {self.must}"
        if self.maximum is not None and fv > self.maximum:
            return f"must be {self.must}"
        return None

    def check(self, v: Any) -> Any:
        """v as the setting's type, or a ParameterError naming the setting."""
        p = self.problem(v)
        if p is not None:
            raise ParameterError(f"{self.name} {p}, got {v!r}")
        if v is None:
            return None
        return self.type(v)

    def parse_cli(self, text: str) -> Any:
        """argparse ``type=``: the text as a value, checked."""
        try:
            v = int(text, self.int_base) if self.type is int else text if self.type is str else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {self.must}, got {text!r}")
        if self.problem(v) is not None:
            raise argparse.ArgumentTypeError(f"must be {self.must}, got {text!r}")
        return v


def _int(name, default, help, minimum=1, must="a positive integer", **kw) -> Setting:
    return Setting(name, int, default, help, minimum=minimum, must=must, **kw)


def _pos_float(name, default, help, must="a positive number", **kw) -> Setting:
    return Setting(name, float, default, help, minimum=0.0, open_minimum=True, must=must, **kw)


@dataclass(frozen=True)
class Stat:
    """A statistic an integrator reports (EXR header, ``--stats`` JSON, RenderResult.stats)."""
    name: str
    help: str


# settings every integrator has
SPP = _int("spp", None, "samples per pixel (pssmlt: mutations per pixel); default: the scene's",
           xml=False, exclusive="budget")
TIME = _pos_float("time", None, "render for this many seconds instead", xml=False, exclusive="budget",
                  metavar="SECONDS", must="a positive number of seconds")
SEED = _int("seed", 0, "random seed (default 0)", minimum=0, maximum=2 ** 32 - 1, must="an integer in [0, 2^32)",
            xml=False, metavar="S", int_base=0)
MAX_DEPTH = _int("max_depth", -1, "maximum path length (-1 = unbounded); default: the scene's",
                 special=(-1,), must="an integer >= 1, or -1 for unbounded", metavar="D")
RR_DEPTH = _int("rr_depth", 5, "depth at which Russian roulette starts; default: the scene's",
                must="an integer >= 1", metavar="D")
HIDE_EMITTERS = Setting("hide_emitters", bool, False, "camera rays do not see emitters", flag=None)
COMMON: Tuple[Setting, ...] = (SPP, TIME, SEED, MAX_DEPTH, RR_DEPTH, HIDE_EMITTERS)

# statistics every integrator reports (render() adds device and scene)
COMMON_STATS: Tuple[Stat, ...] = (
    Stat("integrator", "the integrator's name"),
    Stat("seed", "the random seed"),
    Stat("seconds", "wall time of the render"),
    Stat("spp", "samples per pixel done (pssmlt: mutations per pixel)"),
    Stat("max_depth", "maximum path length as given (-1 = unbounded)"),
    Stat("rr_depth", "Russian roulette start depth"),
    Stat("device", "the OpenCL device"),
    Stat("scene", "the scene file"),
    Stat("units", "work units merged into the image (mltcl/integrators/units.py)"),
    Stat("device_share", "per device or cluster worker: units, spp and seconds (path, bdpt), or chains and "
                         "bootstrap share (pssmlt, mmlt on several devices), or units (tasks: bootstrap ranges, "
                         "chain blocks' rounds), bootstrap ranges and seconds (pssmlt, mmlt on a cluster)"),
    Stat("resumed_from_spp", "samples per pixel (pssmlt: mutations per pixel) in the checkpoint resumed from"),
    Stat("checkpoint", "the checkpoint file written"),
    Stat("phase", "where the render ended: render (its own sampling or chains, finished or, with interrupted, "
                  "stopped), or normalisation (a Metropolis render stopped before its chains started: the image "
                  "is its normalisation passes' BDPT image, spp their samples)"),
    Stat("interrupted", "whether a stop (Ctrl-C, SIGTERM, SIGHUP) ended the render early"),
)


# ============================================================================ integrators
@dataclass(frozen=True)
class IntegratorSpec:
    name: str
    help: str                           # one line, for --integrator and the README
    run: str                            # "module:function", run(ctx, settings, progress) -> RenderResult
    settings: Tuple[Setting, ...]       # COMMON + its own
    stats: Tuple[Stat, ...] = ()        # its own, besides COMMON_STATS
    summary: str = ""                   # optional "module:function", summary(stats) -> extra CLI lines

    def setting(self, name: str) -> Setting:
        for s in self.settings:
            if s.name == name:
                return s
        raise KeyError(name)

    @property
    def own_settings(self) -> Tuple[Setting, ...]:
        return tuple(s for s in self.settings if s not in COMMON)

    @property
    def all_stats(self) -> Tuple[Stat, ...]:
        return COMMON_STATS + self.stats

    def settings_class(self):
        """A dataclass with one field per setting, defaults from the declaration."""
        return _settings_class(self)

    def runner(self) -> Callable:
        return _import(self.run)

    def summary_lines(self, stats: Mapping[str, Any]) -> str:
        """Extra lines for the CLI's summary ("" without a summary function)."""
        return _import(self.summary)(stats) if self.summary else ""


def _import(ref: str) -> Callable:
    mod, _, fn = ref.partition(":")
    return getattr(importlib.import_module(mod), fn)


_CLASSES: Dict[str, type] = {}


def _settings_class(spec: IntegratorSpec) -> type:
    if spec.name not in _CLASSES:
        cls_name = spec.name.capitalize() + "Settings"
        _CLASSES[spec.name] = make_dataclass(cls_name, [(s.name, Any, field(default=s.default))
                                                       for s in spec.settings])
        _CLASSES[spec.name].__doc__ = f"Settings of the {spec.name} integrator (mltcl/integrators/registry.py)."
    return _CLASSES[spec.name]


# the path tracer's manifold next-event estimation (path, and pssmlt's path tracer)
MANIFOLD_NEE = Setting("manifold_nee", bool, False, "manifold next-event estimation: connect to light samples hidden "
                       "behind smooth dielectrics through the refraction chain (Newton's method on the specular "
                       "manifold, MIS with BSDF sampling)")

PATH = IntegratorSpec(
    "path", "unidirectional path tracer with next-event estimation and MIS (the reference)",
    "mltcl.integrators.path:run_path", COMMON + (MANIFOLD_NEE,),
    stats=(Stat("samples_per_s", "camera samples per second"),
           Stat("nonfinite_samples", "NaN/Inf samples discarded")))

BDPT = IntegratorSpec(
    "bdpt", "bidirectional path tracing: every connection strategy, power-heuristic MIS",
    "mltcl.integrators.bdpt:run_bdpt", COMMON + (
        # one strategy family alone, unweighted (tests, and for looking at what each finds):
        # only_t = 1 is pure light tracing, only_s = 1 next-event estimation alone, only_s = 0
        # emitter hitting alone; both given: the one strategy (s, t)
        _int("only_s", None, "use only the strategies with this many light vertices, unweighted",
             minimum=0, must="an integer >= 0", xml=False, metavar="S"),
        _int("only_t", None, "use only the strategies with this many camera vertices, unweighted",
             minimum=1, must="an integer >= 1", xml=False, metavar="T"),
        Setting("strategies", str, None, "also write each strategy's image (weighted and unweighted, "
                "paths of up to 6 segments) as EXR files into this folder", xml=False, metavar="DIR",
                must="a folder name"),
    ),
    stats=(Stat("samples_per_s", "camera samples (each with a light subpath) per second"),
           Stat("nonfinite_samples", "NaN/Inf contributions discarded"),
           Stat("max_depth_effective", "the path-length capacity compiled (max_depth, or 32 for -1)"),
           Stat("strategy_images", "per-strategy EXR files written (the strategies setting)")))

# the chains' targets of path-space MLT (mltcl/integrators/importance.py)
TARGETS = ("luminance", "relative")

# settings of the Metropolis integrators (pssmlt, mmlt)
_P_LARGE = Setting("p_large", float, 0.3, "probability of a large-step mutation (default: pssmlt 0.3, mmlt 0.1)",
                   minimum=0.0, maximum=1.0, must="in [0, 1]", metavar="P")
_MLT_SETTINGS = (
    _int("chains", None, "number of Markov chains (default: 4096, mmlt 16384, on a CPU; 65536 on a GPU)"),
    _P_LARGE,
    _int("bootstrap", None, "bootstrap samples: chain starts are resampled from them (pssmlt: and b is "
                            "estimated; default max(16 x chains, 2^17); mmlt: candidate-pool points, every "
                            "strategy of a point a candidate, default max(8 x chains, 2^17), one pool per round)"),
    Setting("mis", bool, False, "combine large steps with multiple importance sampling"),
    # Kelemen's exponential small step, in PSS units. Kelemen et al. used [1/1024, 1/64];
    # smaller steps win on scenes lit through narrow gaps (bench_mlt on ajar at 30 s:
    # relMSE 0.38 with [1/4096, 1/512], 0.47 with [1/1024, 1/256], 0.53 with [1/1024, 1/128])
    _pos_float("step_s1", 1.0 / 4096.0, "smallest small-step size (PSS units; default: pssmlt 1/4096, mmlt "
                                         "1/2048)", metavar="S"),
    _pos_float("step_s2", 1.0 / 512.0, "largest small-step size (PSS units; default: pssmlt 1/512, mmlt 1/256)",
               metavar="S"),
    _pos_float("film_step_px", 4.0, "largest film perturbation in pixels (smallest: 1/16 of it)",
               metavar="PX"),
)
#: the primary-sample chains' summed counters as reported (mltcl/integrators/primary_sample.py pss_counts:
#: the engine's table, kinds PSS_KIND_* x MLT_COUNT_*)
PSS_COUNT_NAMES = ("proposed_large", "accepted_large", "proposed_small", "accepted_small", "zero_proposals",
                   "nonfinite_proposals")
_MLT_STATS = (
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

PSSMLT = IntegratorSpec(
    "pssmlt", "primary-sample-space MLT (Kelemen et al. 2002) over the path tracer",
    "mltcl.integrators.pssmlt:run_pssmlt", COMMON + _MLT_SETTINGS + (
        MANIFOLD_NEE,
        Setting("reference", str, None, "a reference image (EXR) of the same size: the time series in the "
                "statistics (history) then also records the relMSE after every launch", xml=False,
                metavar="REF", must="an image file name"),
    ),
    stats=_MLT_STATS + (
           Stat("history", "time series: one record per launch (seconds, mutations, mutations_per_s, the "
                           "cumulative proposed/accepted large and small steps, b refined with its SE, relmse "
                           "given a reference); mltcl/diagnostics.py plots it"),
           Stat("bootstrap_history", "b and its standard error as the bootstrap grows: records of "
                                     "(samples, b, b_se) over doubling prefixes of the bootstrap")),
    summary="mltcl.integrators.chain_setup:pss_summary")

_MMLT_DEFAULTS = {"p_large": 0.1, "step_s1": 1.0 / 2048.0, "step_s2": 1.0 / 256.0}
MMLT = IntegratorSpec(
    "mmlt", "multiplexed MLT (Hachisuka et al. 2014): primary-sample chains over BDPT, one per path length",
    # large steps are rarely accepted on hard scenes; fewer win (ajar, 32 mutations per pixel,
    # relMSE: 0.163 with p_large 0.3, 0.155 with 0.1, seeds 1 and 2; at 60 s, p_large 0.05:
    # 0.0099, 0.0094 against 0.1: 0.0096, 0.0091). Small steps twice pssmlt's (ajar at 60 s,
    # seeds 1, 2: [1/4096, 1/512] 0.0110, 0.0107; [1/2048, 1/256] 0.0096, 0.0091; [1/1024,
    # 1/128] 0.0099, 0.0096): a chain's step moves only the coordinates its strategies read.
    "mltcl.integrators.mmlt:run_mmlt", tuple(replace(s, default=_MMLT_DEFAULTS[s.name]) if s.name in _MMLT_DEFAULTS
                                             else s for s in COMMON + _MLT_SETTINGS) + (
        _int("depth", None, "render only the paths of exactly this many segments (default: every length "
                            "up to max_depth)", metavar="K"),
        _int("rounds", None, "restart the chains this many times from fresh candidate pools (default: pools "
                             "take about 20% of a time budget; with spp, one round per 64 mutations per chain)",
             metavar="N"),
        _int("direct_spp", 16, "samples per pixel of the paths of one segment (the camera sees an emitter), "
                               "rendered apart from the chains by BDPT's (0, 2) strategy"),
    ),
    stats=_MLT_STATS + (
        Stat("depths", "per path length: b and its standard error, bootstrap samples, chains, acceptance "
                       "of large and small steps"),
        Stat("max_depth_effective", "the path-length capacity compiled (max_depth, or 32 for -1)"),
        Stat("direct_spp", "samples per pixel of the paths of one segment, rendered apart by BDPT (0: by chains)"),
        Stat("rounds", "rounds: the chains restarted from a fresh candidate pool each"),
        Stat("round_iterations", "iterations per chain per round (-1: one round)"),
        Stat("pool_points", "candidate-pool points of every round together")),
    summary="mltcl.integrators.mmlt:summary")

MLT = IntegratorSpec(
    "mlt", "path-space MLT (Veach and Guibas 1997): chains over path vertices; bidirectional mutation, "
           "lens and caustic perturbations",
    "mltcl.integrators.mlt:run_path_space_mlt", COMMON + (
        _int("chains", None, "number of Markov chains (default: 8192 on a CPU, 65536 on a GPU)"),
        _int("bootstrap", None, "bootstrap samples (MMLT's BDPT strategies) the chain starts are resampled from "
                                "(default max(64 x chains, 2^18), and with a time budget more while they take "
                                "under 10% of it, up to 2^23)"),
        # 20 s, seed 1, relMSE with (p_lens, p_caustic) = (0.25, 0.25) -> (0.5, 0.1): ajar 0.025 ->
        # 0.016, cbox-spheres 0.029 -> 0.021, slit 0.14 -> 0.16 (within its seed-to-seed spread)
        Setting("p_lens", float, 0.5, "probability of a lens perturbation (paths E S* D ..., with the multi-chain "
                                      "extension)", minimum=0.0,
                maximum=1.0, must="in [0, 1]", metavar="P"),
        Setting("p_caustic", float, 0.1, "probability of a caustic perturbation (paths E D S+ D); the rest "
                                          "is the bidirectional mutation", minimum=0.0, maximum=1.0,
                must="in [0, 1]", metavar="P"),
        _int("restart", None, "restart every chain from a fresh bootstrap after this many mutations per chain "
                              "(default: never)", metavar="M"),
        _int("direct_spp", 64, "samples per pixel of the path-traced part rendered apart from the chains: the "
                               "paths on which the camera sees an emitter directly or through specular bounces "
                               "alone (E L, E S+ L), and the share 1 - h of the paths with a short edge"),
        Setting("short_edge", float, 0.02, "length d0, as a fraction of the radius of a sphere around the scene, "
                                           "below which a path's first edge between non-delta vertices, when a "
                                           "delta vertex follows it, makes the path partly the path tracer's: "
                                           "the chains take the share h = smoothstep(d / d0) (0: none)",
                minimum=0.0, must="0 or more", metavar="F"),
        _pos_float("caustic_theta1", 1e-4, "smallest caustic perturbation angle (radians)", metavar="RAD"),
        _pos_float("caustic_theta2", 0.1, "largest caustic perturbation angle (radians)", metavar="RAD"),
        # 60 s, seeds 1, 2, relMSE luminance -> relative: slit 0.090, 0.035 -> 0.117, 0.048 (image mean
        # -0.5%, -6.2%); glass-enclosed 0.063, 0.075 -> 0.069, 0.059 (-1.4%, +5.8%); 30 s: ajar 0.025 ->
        # 0.018, cbox-spheres 0.026 -> 0.012. Relative gives the bright regions, which carry the image
        # mean, few mutations: lower relMSE where chains mix, a noisier image mean everywhere.
        Setting("target", str, "luminance", "the chains' target: luminance (Y(f), Veach's) or relative (Y(f) over "
                                            "a pilot's brightness per 8 x 8 pixels: effort where relMSE measures "
                                            "the error)", special=TARGETS,
                must=" or ".join(TARGETS), metavar="NAME"),
    ),
    stats=(Stat("chains", "number of chains"), Stat("bootstrap_samples", "bootstrap samples"),
           Stat("b", "normalisation b (sum of b per path length)"), Stat("b_se", "its standard error (of the sum: the lengths covary)"),
           Stat("depths", "per path length of 2 or more segments: b and its standard error, and the share of "
                          "the chains' recorded weight at that length (chain_share; it estimates b_k / b) with its "
                          "standard error over the chains (chain_share_se)"),
           Stat("start_failures", "chains whose start path did not evaluate again (they record nothing)"),
           Stat("direct_spp", "samples per pixel of the part path traced apart from the chains (E L, E S+ L, "
                              "and 1 - h of the paths with a short edge)"),
           Stat("short_edge_d0", "the short-edge split's length d0 in scene units (0: none)"),
           Stat("max_depth_effective", "the path-length capacity compiled (max_depth, or 32 for -1)"),
           Stat("p_lens", "lens perturbation probability"), Stat("p_caustic", "caustic perturbation probability"),
           Stat("target", "the chains' target (relative or luminance)"),
           Stat("mutation_kinds", "per mutation kind (bidir, lens, caustic): proposed, accepted, invalid (the kind "
                                  "does not apply or made no path), zero (f = 0) and the acceptance rate"),
           Stat("acceptance", "accepted / all mutations"), Stat("mutations", "mutations executed"),
           Stat("mutations_per_s", "mutations per second"),
           Stat("restarts", "times every chain restarted from a fresh bootstrap (the restart setting)"),
           Stat("autocorrelation", "the chains' correlation between consecutive launches (lag_mutations apart): "
                                   "of the film position (film_x, film_y) and of log I; near 1: the chains "
                                   "hardly move")),
    summary="mltcl.integrators.mlt:summary")

#: name -> spec. One entry per integrator.
INTEGRATORS: Dict[str, IntegratorSpec] = {s.name: s for s in (PATH, BDPT, PSSMLT, MMLT, MLT)}
integrator_settings.declare(lambda: {name: spec.settings for name, spec in INTEGRATORS.items()},
                            fallback=PATH.name)


# ============================================================================ queries
def get(name: str, from_scene: bool = False) -> IntegratorSpec:
    if name not in INTEGRATORS:
        where = (f" (the scene's <integrator type=\"{name}\">; override with --integrator or integrator=)"
                 if from_scene else "")
        raise ParameterError(f"integrator {name!r} is not available{where}; "
                             f"available: {', '.join(sorted(INTEGRATORS))}")
    return INTEGRATORS[name]


def resolve(spec: IntegratorSpec, given: Mapping[str, Any], scene_options: Mapping[str, Any]):
    """The settings object for a render: ``given`` (API keywords; None = not given) over the
    scene file's ``<integrator>`` properties over the declared defaults, each checked."""
    names = {s.name for s in spec.settings}
    for k in given:
        if k not in names:
            raise ParameterError(f"integrator {spec.name!r} has no option {k!r}; "
                                 f"options: {', '.join(sorted(names))}")
    values = {}
    for s in spec.settings:
        v = given.get(s.name)
        if v is None:
            v = scene_options.get(s.name)
        values[s.name] = s.default if v is None else s.check(v)
    return spec.settings_class()(**values)


def checked(spec: IntegratorSpec, settings):
    """``settings`` with every field checked against its declaration (for run functions
    called directly, without :func:`resolve`). A field the settings lack is not checked
    (another integrator's settings run through path's pass: its own, not path's)."""
    for s in spec.settings:
        v = getattr(settings, s.name, None)
        if v is not None:
            s.check(v)
    return settings


def depth(settings) -> Tuple[int, int]:
    """(max_depth, rr_depth) as the kernels take them: -1 -> UNBOUNDED_DEPTH."""
    md = int(settings.max_depth)
    return (UNBOUNDED_DEPTH if md == -1 else md), int(settings.rr_depth)


def record_settings(spec: IntegratorSpec, settings, stats: Dict[str, Any]) -> Dict[str, Any]:
    """The statistics of a render: what the integrator reported, then every setting's value
    that it did not report itself (so the header says how the image was made)."""
    out = dict(stats)
    for s in spec.settings:
        out.setdefault(s.name, getattr(settings, s.name))
    check_stats(spec, out)
    return out


def check_stats(spec: IntegratorSpec, stats: Mapping[str, Any]) -> None:
    """Every reported statistic is a declared Stat or setting (a typo or a new field must be
    declared first)."""
    declared = {s.name for s in spec.all_stats} | {s.name for s in spec.settings}
    extra = sorted(set(stats) - declared)
    if extra:
        raise AssertionError(f"integrator {spec.name!r} reports undeclared statistics: {', '.join(extra)} "
                             "(declare them in mltcl/integrators/registry.py)")


# ============================================================================ CLI
def cli_settings() -> List[Tuple[Setting, List[str]]]:
    """(setting, integrators declaring it) for every non-common setting with a flag, in
    registry order; a setting several integrators share appears once."""
    out: Dict[str, Tuple[Setting, List[str]]] = {}
    for spec in INTEGRATORS.values():
        for s in spec.own_settings:
            if s.cli_flag is None:
                continue
            if s.name in out:
                if out[s.name][0].type is not s.type:
                    raise AssertionError(f"setting {s.name!r} has different types in {out[s.name][1]} and {spec.name}")
                out[s.name][1].append(spec.name)
            else:
                out[s.name] = (s, [spec.name])
    return list(out.values())


def _add_flag(p, s: Setting, help: str) -> None:
    help = help.replace("%", "%%")      # argparse %-formats help texts ("10% of" is no format)
    if s.type is bool:
        p.add_argument(s.cli_flag, dest=s.name, action="store_true", default=None, help=help)
        p.add_argument("--no-" + s.cli_flag[2:], dest=s.name, action="store_false", help="do not")
    else:
        p.add_argument(s.cli_flag, dest=s.name, type=s.parse_cli, default=None, metavar=s.metavar, help=help)


def add_common_cli_arguments(p: argparse.ArgumentParser, names: Sequence[str]) -> None:
    """The flags of the COMMON settings ``names`` (in that order), into parser ``p``."""
    groups: Dict[str, Any] = {}
    for n in names:
        s = next(c for c in COMMON if c.name == n)
        target = p
        if s.exclusive:
            if s.exclusive not in groups:
                groups[s.exclusive] = p.add_mutually_exclusive_group()
            target = groups[s.exclusive]
        _add_flag(target, s, s.help)


def add_integrator_cli_arguments(p: argparse.ArgumentParser) -> None:
    """One argument group per integrator with the flags of its own settings."""
    groups: Dict[str, Any] = {}
    for s, owners in cli_settings():
        g = groups.get(owners[0])
        if g is None:
            g = groups[owners[0]] = p.add_argument_group(
                f"{owners[0]} options (passed to the integrator only when given)")
        _add_flag(g, s, s.help + (f" ({', '.join(owners)})" if len(owners) > 1 else ""))


def cli_options(args: argparse.Namespace) -> Dict[str, Any]:
    """Integrator-specific options the user gave on the command line."""
    return {s.name: getattr(args, s.name) for s, _ in cli_settings() if getattr(args, s.name, None) is not None}


def reject_foreign_options(name: str, options: Iterable[str]) -> None:
    """A flag of another integrator given for ``name``: a ParameterError naming the flags."""
    spec = INTEGRATORS.get(name)
    mine = {s.name for s in spec.settings} if spec else set()
    foreign = [o for o in options if o not in mine]
    if not foreign:
        return
    owners = sorted({i for s, ow in cli_settings() if s.name in foreign for i in ow})
    flags = ", ".join(_flag_text(next(s for s, _ in cli_settings() if s.name == o)) for o in foreign)
    raise ParameterError(f"{flags}: only for --integrator {' or '.join(owners)} "
                         f"(the {name} integrator has no such options)")


def _flag_text(s: Setting) -> str:
    return f"{s.cli_flag}/--no-{s.cli_flag[2:]}" if s.type is bool else s.cli_flag
