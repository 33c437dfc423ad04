"""Diagnostics of a Metropolis render, drawn from its statistics (matplotlib, the
``[plot]`` extra): ``mltcl render --plot FILE``, ``mltcl plot STATS.json -o FILE`` and
:func:`plot_stats`.

pssmlt records a time series in its statistics: ``history`` (one record per launch:
seconds, mutations, mutations/s, the cumulative proposed and accepted large and small
steps, b refined by the large steps with its standard error, and the relMSE against a
``reference`` when one was given) and ``bootstrap_history`` (b and its standard error
over doubling prefixes of the bootstrap). The figure has four panels:

1. acceptance of large and small steps per launch, against time;
2. b with +-1 standard error against the samples behind it: the bootstrap as it grows,
   then as the large steps refine it;
3. mutations per second of each launch;
4. relMSE against time (log-log), given a reference.
"""
from __future__ import annotations

import json
import os

import numpy as np

from mltcl.errors import ImageIOError, ParameterError
from mltcl.plots import pyplot, save


def load_stats(src) -> dict:
    """Statistics from a dict, a RenderResult or a ``--stats`` JSON file."""
    if hasattr(src, "stats") and hasattr(src, "image"):
        return dict(src.stats or {})
    if isinstance(src, dict):
        return src
    path = os.fspath(src)
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except OSError as e:
        raise ImageIOError(f"cannot read statistics {path!r}: {e}") from e
    except ValueError as e:
        raise ParameterError(f"{path}: not a statistics JSON file ({e})") from e


def _series(history, key):
    return np.array([float(r[key]) if r.get(key) is not None else np.nan for r in history])


def _interval_rate(history, accepted, proposed):
    a, p = _series(history, accepted), _series(history, proposed)
    da, dp = np.diff(a, prepend=0.0), np.diff(p, prepend=0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(dp > 0, da / dp, np.nan)


def plot_stats(src, path=None):
    """Draw the diagnostics of ``src`` (statistics dict, RenderResult or JSON path); save
    to ``path`` (format from the extension) or, without one, return the Figure (a
    notebook shows it)."""
    st = load_stats(src)
    history = st.get("history")
    if not history:
        raise ParameterError(f"no time series to plot: the {st.get('integrator', '?')} integrator records "
                             "none (pssmlt does: its statistics have a 'history')")
    plt = pyplot()
    t = _series(history, "seconds")
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    a = ax[0][0]
    a.plot(t, _interval_rate(history, "accepted_large", "proposed_large"), "o-", ms=3, label="large steps")
    a.plot(t, _interval_rate(history, "accepted_small", "proposed_small"), "s-", ms=3, label="small steps")
    a.set(title="acceptance per launch", xlabel="time (s)", ylabel="accepted / proposed", ylim=(0, 1))
    a.legend(fontsize=8)

    a = ax[0][1]
    boot = st.get("bootstrap_history") or []
    if boot:
        n, b, se = (np.array([r[k] for r in boot], float) for k in ("samples", "b", "b_se"))
        a.errorbar(n, b, yerr=se, fmt="o-", ms=3, capsize=2, label="bootstrap")
    n, b, se = _series(history, "b_samples"), _series(history, "b"), _series(history, "b_se")
    a.fill_between(n, b - se, b + se, alpha=0.25, color="tab:orange")
    a.plot(n, b, "-", color="tab:orange", label="refined by large steps")
    a.set(title="normalisation b ± 1 SE", xlabel="independent samples", ylabel="b", xscale="log")
    a.legend(fontsize=8)

    a = ax[1][0]
    a.plot(t, _series(history, "mutations_per_s"), "o-", ms=3)
    a.set(title="mutations per second (each launch)", xlabel="time (s)", ylabel="mutations / s", ylim=(0, None))

    a = ax[1][1]
    rel = _series(history, "relmse")
    if np.isfinite(rel).any():
        a.loglog(t, rel, "o-", ms=3)
        a.set(title=f"relMSE against {os.path.basename(str(st.get('reference', 'the reference')))}",
              xlabel="time (s)", ylabel="relMSE")
    else:
        a.axis("off")
        a.text(0.5, 0.5, "relMSE against time:\nrender with --reference REF", ha="center", va="center")
    fig.suptitle(f"{st.get('integrator', '?')}: {os.path.basename(str(st.get('scene', '')))}, "
                 f"{st.get('chains', '?')} chains, p_large {st.get('p_large', '?')}", fontsize=10)
    fig.tight_layout()
    if path is None:
        plt.close(fig)          # returned, not drawn twice by a notebook's inline backend
        return fig
    return save(fig, path)


# ----------------------------------------------------------------------------- CLI
def register_cli(subparsers):
    p = subparsers.add_parser("plot", help="plot the diagnostics of a render's statistics (--stats JSON)",
                              description="plot the diagnostics of a render's statistics (the OUT.json of "
                                          "mltcl render --stats); needs the [plot] extra")
    p.add_argument("stats", metavar="STATS.json")
    p.add_argument("-o", "--output", metavar="FILE", default=None,
                   help="the figure (.png, .pdf, .svg); default STATS.png")
    p.set_defaults(func=_cli_plot)
    return p


def _cli_plot(args) -> int:
    out = args.output or os.path.splitext(args.stats)[0] + ".png"
    print(f"diagnostics -> {plot_stats(args.stats, out)}")
    return 0
