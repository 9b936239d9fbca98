#!/usr/bin/env python3
"""keypose-cli with no display at all (issue 17, "Export anywhere"): `thumbnails` of one clip and
of a temporary library of real clips, run with DISPLAY, WAYLAND_DISPLAY and XAUTHORITY removed
from the child's environment and no Xvfb (ctest runs under script/test's xvfb-run: the display
is taken away here). Also `--help` and a non-GL command, and QT_QPA_PLATFORM=offscreen (which
alone cannot make a GL context without an X server).

    test_headless_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure; prints 'N passed, 0 failed' at the end."""
import json
import os
import shutil
import sys
import tempfile

from PIL import Image, ImageChops, ImageStat

from cli_check import check, clip, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)

NO_DISPLAY = {k: v for k, v in os.environ.items()
              if k not in ("DISPLAY", "WAYLAND_DISPLAY", "XAUTHORITY", "QT_QPA_PLATFORM")}
BACKGROUND = (245, 245, 242)  # ThumbnailOptions::background


def headless(*args, **extra):
    return run(*args, env={**NO_DISPLAY, **extra})


def analysed_keyposes(path):
    r = headless("analyze", path, "--json", "-", "--no-progress")
    check("analyze exits 0 with no display", r.returncode == 0, r.stderr)
    doc = json.loads(r.stdout)
    doc = doc[0] if isinstance(doc, list) else doc
    if "clips" in doc:
        doc = doc["clips"][0]
    return [k["frame"] for k in doc["keyposes"]]


def check_pictures(folder, base, frames, size, what):
    """One PNG per frame, of the size asked, each with a figure on it: the pixels that differ
    from the background cover between 1% and 60% of the picture (a blank or all-black image,
    or a skeleton missing, fails)."""
    pngs = sorted(f for f in os.listdir(folder) if f.endswith(".png") and f != "sheet.png")
    got = [int(f[len(base) + 1:-4]) for f in pngs]
    check(what + ": one PNG per keypose", got == frames, "%s vs %s" % (got, frames))
    for f in pngs:
        image = Image.open(os.path.join(folder, f)).convert("RGB")
        check(what + ": size of " + f, image.size == size, str(image.size))
        bg = Image.new("RGB", image.size, BACKGROUND)
        diff = ImageChops.difference(image, bg).convert("L").point(lambda v: 255 if v > 24 else 0)
        covered = ImageStat.Stat(diff).mean[0] / 255
        check(what + ": a figure on " + f, 0.01 < covered < 0.6, "covered %.3f" % covered)


tmp = tempfile.mkdtemp(prefix="keypose-headless-cli-")
try:
    r = headless("--help")
    check("--help with no display", r.returncode == 0 and "thumbnails" in r.stdout, r.stderr)
    r = headless("thumbnails", "--help")
    check("thumbnails --help with no display", r.returncode == 0, r.stderr)

    walk = clip("bvh/07_01.bvh")
    frames = analysed_keyposes(walk)
    check("the walk has keyposes", len(frames) >= 2, str(frames))

    # One clip: exit 0 (not SIGABRT, as before), every keypose drawn, the contact sheet.
    out = os.path.join(tmp, "one")
    r = headless("thumbnails", walk, "--out", out, "--size", "160x120", "--sheet")
    check("thumbnails CLIP exits 0 with no display", r.returncode == 0,
          "rc %d: %s" % (r.returncode, r.stderr))
    check_pictures(out, "07_01", frames, (160, 120), "one clip")
    check("contact sheet", os.path.exists(os.path.join(out, "sheet.png")))

    # QT_QPA_PLATFORM=offscreen with no display: the same route, not "cannot create a context".
    out = os.path.join(tmp, "offscreen")
    r = headless("thumbnails", walk, "--out", out, "--size", "96x96", QT_QPA_PLATFORM="offscreen")
    check("QT_QPA_PLATFORM=offscreen with no display exits 0", r.returncode == 0, r.stderr)
    check_pictures(out, "07_01", frames, (96, 96), "offscreen")

    # No display and no EGL either (glvnd finds no vendor library): a clear error and exit 1,
    # not an abort (eglfs' qFatal, or xcb's before).
    r = headless("thumbnails", walk, "--out", os.path.join(tmp, "no-egl"),
                 __EGL_VENDOR_LIBRARY_FILENAMES=os.path.join(tmp, "no-such-vendor.json"))
    check("no EGL: exit 1 with a message", r.returncode == 1 and "EGL" in r.stderr,
          "rc %d: %s" % (r.returncode, r.stderr))

    # A library of real clips copied from the shared folder, indexed, exported.
    lib = os.path.join(tmp, "lib")
    rels = ["bvh/07_01.bvh", "bvh/05_20.bvh", "bvh/13_10.bvh"]
    for rel in rels:
        os.makedirs(os.path.dirname(os.path.join(lib, rel)), exist_ok=True)
        shutil.copy(clip(rel), os.path.join(lib, rel))
    r = headless("index", lib, "--jobs", "2", "--no-progress")
    check("index exits 0", r.returncode == 0, r.stderr)
    r = headless("list", lib, "--json", "-")
    check("list exits 0", r.returncode == 0, r.stderr)
    listed = {c["path"]: c["keyposes"] for c in json.loads(r.stdout)["clips"]}
    check("every clip indexed with keyposes", all(listed.get(rel) for rel in rels), str(listed))
    out = os.path.join(tmp, "thumbs")
    r = headless("thumbnails", "--library", lib, "--out", out, "--size", "160x160")
    check("thumbnails --library exits 0 with no display", r.returncode == 0,
          "rc %d: %s" % (r.returncode, r.stderr))
    for rel in rels:
        folder = os.path.join(out, os.path.splitext(rel)[0])
        check_pictures(folder, os.path.basename(os.path.splitext(rel)[0]), listed[rel],
                       (160, 160), rel)
finally:
    shutil.rmtree(tmp, ignore_errors=True)
finish()
