#!/usr/bin/env python3
"""`keypose-cli align` end to end (issue 19): real walks, two and three at once; the JSON's rows
hold every keypose `analyze --json` reports for each clip exactly once, in time order; a clip
against itself pairs every keypose with itself at distance 0 and an identity time map; the text
table has a line per row; bad input (one clip, a missing file, a skeleton with no human roles, an
unwritable --json folder as uid 65534) exits non-zero with a message and writes nothing.

    test_align_cli.py PATH/TO/keypose-cli [--gui ON|OFF]

With the GUI built, `thumbnails --align` too: DIR/aligned.png has a row per clip and a column per
alignment row, a drawn cell where the JSON has a keypose and an empty one where it has null.

Exits non-zero on the first failure."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from cli_check import check, clip, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
GUI = len(sys.argv) > 3 and sys.argv[2] == "--gui" and sys.argv[3] == "ON"
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(HERE, "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)

a, b, c = clip("bvh/07_01.bvh"), clip("bvh/08_01.bvh"), clip("asf-amc/07_02.amc")
tmp = tempfile.mkdtemp(prefix="keypose-align-cli-")
try:
    def keyposes(path):
        out = os.path.join(tmp, os.path.basename(path) + ".analysis.json")
        r = run("analyze", path, "--json", out)
        check(os.path.basename(path) + ": analyze exits 0", r.returncode == 0, r.stderr)
        return [k["frame"] for k in json.load(open(out))["keyposes"]]

    expected = {p: keyposes(p) for p in (a, b, c)}
    for clips in ([a, b], [a, b, c]):
        names = " / ".join(os.path.basename(p) for p in clips)
        out = os.path.join(tmp, "align.json")
        r = run("align", *clips, "--json", out)
        check(names + ": align exits 0", r.returncode == 0, r.stderr)
        doc = json.load(open(out))
        check(names + ": one column per clip in every row",
              all(len(row) == len(clips) for row in doc["pairs"]))
        for i, p in enumerate(clips):
            column = [row[i] for row in doc["pairs"] if row[i] is not None]
            check(names + ": every keypose of %s once, in time order" % os.path.basename(p),
                  column == expected[p], str((column, expected[p])))
            check(names + ": clip %d's keyposes as analyze finds them" % i,
                  doc["clips"][i]["keyposes"] == expected[p])
        matched = sum(1 for row in doc["pairs"] for v in row[1:] if v is not None and row[0] is not None)
        check(names + ": matched counts the pairs with the first clip", doc["matched"] == matched,
              str((doc["matched"], matched)))
        check(names + ": one distance per pair, their mean",
              len(doc["distances"]) == matched
              and abs(doc["mean_distance"] - sum(doc["distances"]) / max(1, matched)) < 1e-12)
        check(names + ": walks match most keyposes", matched >= len(clips) - 1 and doc["mean_distance"] < 0.1,
              str(doc["mean_distance"]))
        check(names + ": common times in order", doc["common_times"] == sorted(doc["common_times"]))
        for i, cl in enumerate(doc["clips"][1:], 1):
            knots = cl["time_map"]
            check(names + ": clip %d's time map rises through its matched keyposes" % i,
                  all(k2[0] > k1[0] and k2[1] > k1[1] for k1, k2 in zip(knots, knots[1:])))
            fps = cl["fps"]
            pairs = [(row[0], row[i]) for row in doc["pairs"] if row[0] is not None and row[i] is not None]
            check(names + ": the knots are the matched keyposes' times",
                  [[round(t, 9), round(u, 9)] for t, u in knots]
                  == [[round(f / fps, 9), round(g / doc["clips"][0]["fps"], 9)] for g, f in pairs])
        # The text table: a header and a line per row.
        r = run("align", *clips)
        check(names + ": text output, a line per row",
              r.returncode == 0 and len(r.stdout.strip().splitlines()) == 1 + len(doc["pairs"]), r.stdout)

    # Against itself: identity.
    r = run("align", a, a, "--json", "-")
    check("self: exits 0, JSON alone on stdout", r.returncode == 0, r.stderr)
    doc = json.loads(r.stdout)
    check("self: every keypose with itself", all(row[0] == row[1] for row in doc["pairs"])
          and len(doc["pairs"]) == len(expected[a]))
    check("self: distance 0", doc["mean_distance"] < 1e-9, str(doc["mean_distance"]))
    check("self: identity time map", all(abs(t - u) < 1e-12 for t, u in doc["clips"][1]["time_map"]))

    if GUI:
        from PIL import Image
        out = os.path.join(tmp, "sheet")
        r = run("align", a, clip("bvh/12_01.bvh"), "--json", os.path.join(tmp, "two.json"))
        doc = json.load(open(os.path.join(tmp, "two.json")))
        r = run("thumbnails", "--align", a, clip("bvh/12_01.bvh"), "--out", out, "--size", "128x128")
        check("thumbnails --align: exits 0", r.returncode == 0, r.stderr)
        im = Image.open(os.path.join(out, "aligned.png")).convert("RGB")
        cols, rows = len(doc["pairs"]), 2
        step, cell, top, row_step = 138, 128, 40, 128 + 24 + 10  # cells 128 px, 10 px apart, labels 24 px
        check("aligned sheet: a row per clip", im.size[1] == top + rows * row_step, str(im.size))
        for r_ in range(rows):
            for c_ in range(cols):
                x0 = im.size[0] - (cols - c_) * step
                y0 = top + r_ * row_step
                inner = im.crop((x0 + 3, y0 + 3, x0 + cell - 3, y0 + cell - 3))
                colours = inner.getcolors(maxcolors=1 << 16) or [(0, (0, 0, 0))] * 99
                drawn = len(colours) > 20
                want = doc["pairs"][c_][r_] is not None
                check("aligned sheet: cell (%d, %d) %s" % (r_, c_, "drawn" if want else "empty"),
                      drawn == want, "%d colours" % len(colours))

    # Bad input.
    r = run("align", a)
    check("one clip: refused, saying two are needed", r.returncode != 0 and "At least 2" in (r.stderr + r.stdout), r.stderr)
    r = run("align", a, os.path.join(tmp, "nope.bvh"))
    check("missing file: refused by name", r.returncode != 0 and "nope.bvh" in (r.stderr + r.stdout), r.stderr)
    creature = os.path.join(tmp, "creature.bvh")
    with open(creature, "w") as f:
        f.write("HIERARCHY\nROOT body\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
                "Zrotation Xrotation Yrotation\n JOINT tail\n {\n  OFFSET 0 0 -10\n  CHANNELS 3 "
                "Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 0 -10\n  }\n }\n}\n"
                "MOTION\nFrames: 40\nFrame Time: 0.033333\n")
        for i in range(40):
            f.write("%d 0 0 0 %d 0 %d 0 0\n" % (i, i * 3, (i * 7) % 30))
    r = run("align", a, creature)
    check("no human roles: exit 1 naming the clip", r.returncode == 1
          and "creature.bvh: error: no human joint roles" in r.stderr, r.stderr)
    ro = os.path.join(tmp, "ro")
    os.mkdir(ro)
    os.chmod(tmp, 0o755)
    os.chmod(ro, 0o555)
    shutil.copy(a, os.path.join(tmp, "a.bvh"))
    os.chmod(os.path.join(tmp, "a.bvh"), 0o644)
    r = subprocess.run(["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", CLI, "align",
                        os.path.join(tmp, "a.bvh"), os.path.join(tmp, "a.bvh"), "--json",
                        os.path.join(ro, "out.json")], capture_output=True, text=True, timeout=120)
    check("unwritable --json folder: exit 1 with the path", r.returncode == 1 and "out.json" in r.stderr,
          r.stderr)
    check("unwritable --json folder: nothing written", os.listdir(ro) == [])
finally:
    shutil.rmtree(tmp, ignore_errors=True)
finish()
