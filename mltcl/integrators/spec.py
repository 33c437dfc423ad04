"""What an integrator declares about itself: its settings (:class:`Setting`, with the
defaults it chooses from the device, :class:`Chosen`), its statistics (:class:`Stat`) and its
:class:`IntegratorSpec`. Each integrator module declares its own ``SPEC`` beside its run
function (mltcl/integrators/path.py .. mlt.py); mltcl/integrators/registry.py collects them.

This module imports no integrator code (the sample passes of passes.py and the Metropolis
setup of chain_setup.py declare the settings they share from it).
"""
from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass, field, make_dataclass
from fractions import Fraction
from typing import Any, Callable, Dict, Iterable, Mapping, Optional, Sequence, Tuple

import numpy as np

from mltcl.errors import ParameterError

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
    chosen: Optional["Chosen"] = None   # default None: the value the integrator then chooses
    default_words: str = ""             # default None: what not giving it means, in words

    @property
    def default_text(self) -> str:
        """The default in words, for help and the README: the chosen rule's text, or the value."""
        if self.chosen is not None:
            return self.chosen.text
        return self.default_words or value_text(self.default)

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


@dataclass(frozen=True)
class Chosen:
    """The default of a setting declared with ``default=None`` that its integrator chooses:
    ``rule(values, device)`` gives it from the settings chosen so far (declaration order)
    and the render's first device; ``text`` says it in words (help, README)."""
    text: str
    rule: Callable[[Any, Any], Any]


def value_text(v: Any) -> str:
    """A default as the help and the README write it: none, true/false, 1/4096, 0.02."""
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and 0 < v < 1:
        f = Fraction(v).limit_denominator(1 << 20)
        if f.numerator == 1 and float(f) == v and f.denominator >= 64 and f.denominator & (f.denominator - 1) == 0:
            return f"1/{f.denominator}"
    return f"{v:g}" if isinstance(v, float) else str(v)


def int_setting(name, default, help, minimum=1, must="a positive integer", **kw) -> Setting:
    return Setting(name, int, default, help, minimum=minimum, must=must, **kw)


def positive_float(name, default, help, must="a positive number", **kw) -> Setting:
    return Setting(name, float, default, help, minimum=0.0, open_minimum=True, must=must, **kw)


@dataclass(frozen=True)
class Stat:
    """A statistic an integrator reports (EXR header, ``--stats`` JSON, RenderResult.stats)."""
    name: str
    help: str


# settings every integrator has
SPP = int_setting("spp", None, "samples per pixel (Metropolis: mutations per pixel)", xml=False,
                  exclusive="budget", default_words="the scene's sample_count")
TIME = positive_float("time", None, "render for this many seconds instead of spp", xml=False, exclusive="budget",
                      metavar="SECONDS", must="a positive number of seconds")
SEED = int_setting("seed", 0, "random seed", minimum=0, maximum=2 ** 32 - 1,
                   must="an integer in [0, 2^32)", xml=False, metavar="S", int_base=0)
MAX_DEPTH = int_setting("max_depth", -1, "maximum path length in segments (-1: unbounded; bdpt, mmlt, mlt: 32)",
                        special=(-1,), must="an integer >= 1, or -1 for unbounded", metavar="D",
                        default_words="the scene's, else -1")
RR_DEPTH = int_setting("rr_depth", 5, "depth at which Russian roulette starts", must="an integer >= 1",
                       metavar="D", default_words="the scene's, else 5")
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
                  "stopped), or the phase a Metropolis render was stopped in before its chains ran (bootstrap, "
                  "direct, pool, normalisation, side, start; mltcl/phases.py): the image is that of its phases "
                  "so far, spp their samples per pixel"),
    Stat("interrupted", "whether a stop (Ctrl-C, SIGTERM, SIGHUP) ended the render early"),
)


# ============================================================================ integrators
@dataclass(frozen=True)
class IntegratorSpec:
    """An integrator as the registry, the API, the CLI, the scene parser and the README see it."""
    name: str
    help: str                           # one line, for --integrator and the README
    run: Callable                       # run(ctx, settings, progress) -> RenderResult
    settings: Tuple[Setting, ...]       # COMMON + its own
    stats: Tuple[Stat, ...] = ()        # its own, besides COMMON_STATS
    summary: Optional[Callable] = None  # summary(stats) -> extra CLI lines
    rank: int = 100                     # place in listings (help, README): lowest first, then by name
    #: programs(options, outline, device) -> [(entry, defines, launches)]: the programs a
    #: render on ``device`` with the settings in ``options`` (a dict; a setting left out has
    #: its default) of a scene of that mltcl.scene.load.Outline builds, without the scene's defines, and its
    #: first launches ((kernel declaration, items) pairs; see device.program.warm_launch)
    #: (mltcl/prebuild.py starts them while the scene loads; None: none known)
    programs: Optional[Callable] = None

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
        return settings_class(self.name, self.settings)

    def choose(self, settings, device):
        """``settings`` with the value of every setting not given (None) that declares a
        :class:`Chosen` default filled in by its rule, in declaration order."""
        for s in self.settings:
            if s.chosen is not None and getattr(settings, s.name) is None:
                settings = dataclasses.replace(settings, **{s.name: s.check(s.chosen.rule(settings, device))})
        return settings

    def summary_lines(self, stats: Mapping[str, Any]) -> str:
        """Extra lines for the CLI's summary ("" without a summary function)."""
        return self.summary(stats) if self.summary else ""


_CLASSES: Dict[str, Tuple[Tuple[Setting, ...], type]] = {}


def settings_class(name: str, settings: Sequence[Setting]) -> type:
    """The settings dataclass of integrator (or pass) ``name``: one field per setting, its
    default the declared one; one class per name."""
    settings = tuple(settings)
    if name not in _CLASSES:
        cls = make_dataclass(name.capitalize() + "Settings", [(s.name, Any, field(default=s.default))
                                                            for s in settings])
        cls.__doc__ = f"Settings of {name} (its SPEC, mltcl/integrators/{name}.py)."
        _CLASSES[name] = (settings, cls)
    declared, cls = _CLASSES[name]
    if declared != settings:
        raise AssertionError(f"two different settings declarations named {name!r}")
    return cls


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


def checked(declared: Iterable[Setting], settings):
    """``settings`` with every field checked against its declaration ``declared`` (a spec's
    settings or a pass's; for run functions called directly, without :func:`resolve`). A
    field the settings lack is not checked (another integrator's settings run through
    path's pass: its own, not path's)."""
    for s in declared:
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
                             "(declare them in its SPEC)")
