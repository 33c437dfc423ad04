#!/usr/bin/env python3
"""Published Mitsuba scene files tried as a new user would: each stored file
(tests/data/published/{v3,v06}/*.xml, sources in tests/data/published/SOURCES.md) with its
meshes and textures replaced by small files of the same format (tests/data/published/assets.py),
loaded with the integrator overridden (`--integrator path`) and rendered at 16 x 12, 1 spp.

Each file's result: `renders`, `error: <the message>` (an MltclError: a plain error), or
`crash: <type>: <message>` (anything else: a bug). Prints one JSON object (bench/README.md)
with the per-file results and the counts; `--table` prints the Markdown table of
docs/published-scenes.md instead.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import sys
import tempfile
import traceback
import warnings

from common import REPO, emit, log  # noqa: F401  (puts the repo on sys.path)

sys.path.insert(0, os.path.join(REPO, "tests", "data", "published"))
from assets import make_assets  # noqa: E402

import mltcl  # noqa: E402
from mltcl.errors import MltclError  # noqa: E402
from mltcl.scene.load import load_scene_to_render  # noqa: E402

PUBLISHED = os.path.join(REPO, "tests", "data", "published")


def stored_files():
    return sorted(glob.glob(os.path.join(PUBLISHED, "v3", "*.xml"))) + \
        sorted(glob.glob(os.path.join(PUBLISHED, "v06", "*.xml"))) + \
        sorted(glob.glob(os.path.join(PUBLISHED, "other", "*.xml")))


def uses_media(xml) -> bool:
    """Whether the file uses participating media (a <medium>, <volume> or <phase>): the
    trial's counts leave those out."""
    text = open(xml, encoding="utf-8", errors="replace").read()
    return any(t in text for t in ("<medium", "<volume", "<phase"))


def try_file(xml, device=None, res=(16, 12), spp=1):
    """('renders' | 'error' | 'crash', message, warnings)."""
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            path = make_assets(xml, tmp)
            scene = load_scene_to_render(path, {}, "path")
            scene.camera.width, scene.camera.height = res
            img = mltcl.render(scene, integrator="path", spp=spp, device=device)
            if img.shape[:2] != (res[1], res[0]):
                return "crash", f"image shape {img.shape}", []
            result = ("renders", "", [])
        except MltclError as e:
            result = ("error", str(e).replace(tmp + os.sep, ""), [])
        except Exception as e:  # noqa: BLE001 - a crash is what this looks for
            tb = traceback.extract_tb(e.__traceback__)[-1]
            result = ("crash", f"{type(e).__name__}: {e} ({os.path.basename(tb.filename)}:{tb.lineno})", [])
        notes = [str(w.message).replace(tmp + os.sep, "") for w in caught]
        return result[0], result[1], notes


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--table", action="store_true", help="print the Markdown table instead of JSON")
    ap.add_argument("files", nargs="*", help="only these stored files (default: all)")
    args = ap.parse_args()
    files = args.files or stored_files()
    rows = []
    for xml in files:
        kind = os.path.basename(os.path.dirname(os.path.abspath(xml)))
        status, msg, notes = try_file(xml)
        log(f"{kind}/{os.path.basename(xml)}: {status} {msg}")
        rows.append(dict(file=f"{kind}/{os.path.basename(xml)}", format=kind, result=status,
                         message=msg.split("\n")[0], warnings=notes, media=uses_media(xml)))
    counts = {}
    for fmt in ("v3", "v06", "other"):
        sel = [r for r in rows if r["format"] == fmt]
        counts[fmt] = dict(total=len(sel), renders=sum(r["result"] == "renders" for r in sel),
                           media=sum(r["media"] for r in sel), errors=sum(r["result"] == "error" for r in sel),
                           crashes=sum(r["result"] == "crash" for r in sel))
    if args.table:
        for r in rows:
            res = "renders" if r["result"] == "renders" else f"{r['result']}: {r['message']}"
            media = " (uses media)" if r["media"] else ""
            print(f"| `{r['file']}`{media} | {res.replace('|', '/')} |")
        print(json.dumps(counts))
        return
    emit("published_trial", dict(counts=counts, files=rows))


if __name__ == "__main__":
    main()
