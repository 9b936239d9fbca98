#!/usr/bin/env python3
"""`keypose-cli eval --reconstruction` and `compare`'s reconstruction column end to end on real
clips with tests/data/truth: the JSON keys ("reconstruction" and "uniform_reconstruction", each
with mean / max / velocity), every figure finite and >= 0 with mean <= max, the text columns,
eval's figures equal to compare's for the same method and preset, and no figures without the
flag.

    test_reconstruction_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure."""
import json
import math
import os
import sys

CLI = sys.argv[1]
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(ROOT, "..", "shared", "mocap")
sys.path.insert(0, HERE)
from cli_check import TRUTH, check, clip, configure, finish, run  # noqa: E402

configure(CLI, MOCAP)
KEYS = ("reconstruction", "uniform_reconstruction")


def figures_ok(name, rec):
    check("%s: mean, max, velocity" % name, sorted(rec) == ["max", "mean", "velocity"], rec)
    check("%s: finite and >= 0" % name,
          all(isinstance(v, float) and math.isfinite(v) and v >= 0 for v in rec.values()), rec)
    check("%s: mean <= max" % name, rec["mean"] <= rec["max"], rec)


clips = [clip("bvh/07_01.bvh"), clip("asf-amc/07_02.amc")]
r = run("eval", *clips, "--truth", TRUTH, "--reconstruction", "--json", "-")
check("eval --reconstruction exits 0", r.returncode == 0, r.stderr)
doc = json.loads(r.stdout)
for c in doc["clips"]:
    name = os.path.basename(c["clip"])
    for k in KEYS:
        check("%s carries %s" % (name, k), k in c, sorted(c))
        figures_ok("%s %s" % (name, k), c[k])
    # Rebuilt from a handful of keyposes, a walk is off by well under a body height on average.
    check("%s: mean error under 0.5 body heights" % name, c["reconstruction"]["mean"] < 0.5,
          c["reconstruction"])
check("the table has the reconstruction columns",
      all(h in r.stderr for h in ("rmean", "rmax", "rvel", "umean", "umax", "uvel")), r.stderr)
check("the table shows 07_01's mean error",
      "%.4f" % doc["clips"][0]["reconstruction"]["mean"] in r.stderr, r.stderr)

plain = run("eval", clips[0], "--truth", TRUTH, "--json", "-")
check("without --reconstruction: no figures",
      plain.returncode == 0 and not any(k in json.loads(plain.stdout)["clips"][0] for k in KEYS)
      and "rmean" not in plain.stderr, plain.stdout)

# compare: every method's cell carries the same figures; the adaptive cell is eval's (the walk
# preset is not the adaptive method's business, so eval's defaults are the same keyposes).
r = run("compare", *clips, "--truth", TRUTH, "--json", "-")
check("compare exits 0", r.returncode == 0, r.stderr)
cmp_doc = json.loads(r.stdout)
for c in cmp_doc["clips"]:
    for cell in c["results"]:
        for k in KEYS:
            figures_ok("compare %s %s %s" % (os.path.basename(c["clip"]), cell["method"], k),
                       cell[k])
for c, e in zip(cmp_doc["clips"], doc["clips"]):
    check("compare's adaptive reconstruction is eval's (%s)" % os.path.basename(c["clip"]),
          c["results"][0]["method"] == "adaptive"
          and all(abs(c["results"][0][k][f] - e[k][f]) < 1e-12 for k in KEYS
                  for f in ("mean", "max", "velocity")), (c["results"][0], e))
check("compare's header has a rec column per method",
      r.stderr.splitlines()[0].split().count("rec") == len(cmp_doc["methods"]), r.stderr)
check("compare's category mean has the reconstruction mean",
      all("reconstruction_mean" in m for m in cmp_doc["categories"][0]["means"]), cmp_doc["categories"])
finish()
