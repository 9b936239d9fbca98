#!/usr/bin/env python3
"""`keypose-cli demo-library OUT` end to end (issue 21): it writes >= 20 clips with their truth
files (one ASF/AMC pair), leaves a current folder alone with --if-stale, refuses an OUT it cannot
write with a clear error; and `keypose-cli eval` on the written library scores the paper's method
against the generator's truth with F within sane bounds on the walks, the same F on the walk and
its Z-up and x100 copies (units and axes must not matter), and pairs within tolerance.

    test_demo_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure."""
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from cli_check import check, configure, finish, run  # noqa: E402

CLI = sys.argv[1]
configure(CLI, "")

tmp = tempfile.mkdtemp(prefix="keypose-demo-test-")
try:
    out = os.path.join(tmp, "demo")
    r = run("demo-library", out)
    check("demo-library exits 0", r.returncode == 0, r.stderr)
    clips = sorted(glob.glob(os.path.join(out, "*.bvh")) + glob.glob(os.path.join(out, "*.amc")))
    check(">= 20 clips", len(clips) >= 20, str(len(clips)))
    check("one ASF/AMC pair", len(glob.glob(os.path.join(out, "*.amc"))) == 1
          and len(glob.glob(os.path.join(out, "*.asf"))) == 1)
    check("the message counts the clips", ("wrote %d demo clips" % len(clips)) in r.stdout, r.stdout)
    for c in clips:
        t = c + ".truth.json"
        check(os.path.basename(t) + " exists", os.path.exists(t))
        doc = json.load(open(t))
        check(os.path.basename(t) + " is a truth file for its clip",
              doc["format"] == "keypose-truth" and doc["clip"] == os.path.basename(c)
              and len(doc["frames"]) >= 3 and doc["made_by"].startswith("keypose demo-library"))
    check("README.txt names the generator version",
          open(os.path.join(out, "README.txt")).readline().startswith(
              "Keypose demo library, generator version "))

    # --if-stale: a current folder is left as it is.
    before = {f: os.stat(f).st_mtime_ns for f in clips}
    r = run("demo-library", out, "--if-stale")
    check("--if-stale exits 0", r.returncode == 0, r.stderr)
    check("--if-stale says current", "current" in r.stdout, r.stdout)
    check("--if-stale writes nothing", before == {f: os.stat(f).st_mtime_ns for f in clips})
    os.remove(os.path.join(out, "wave.bvh"))
    r = run("demo-library", out, "--if-stale")
    check("--if-stale rewrites a folder with a clip missing",
          r.returncode == 0 and os.path.exists(os.path.join(out, "wave.bvh")), r.stdout + r.stderr)

    # An OUT that is a file: a clear error, exit 1, no crash.
    blocker = os.path.join(tmp, "a-file")
    open(blocker, "w").write("x")
    r = run("demo-library", os.path.join(blocker, "demo"))
    check("an unwritable OUT exits 1", r.returncode == 1, "%d %s" % (r.returncode, r.stderr))
    check("an unwritable OUT names the folder", "a-file" in r.stderr and "error" in r.stderr,
          r.stderr)

    # A read-only parent folder, for real: as an unprivileged user (CI runs as root, who
    # writes anywhere).
    setpriv = shutil.which("setpriv")
    if os.geteuid() == 0 and setpriv:
        ro = os.path.join(tmp, "read-only")
        os.mkdir(ro, 0o555)
        os.chmod(tmp, 0o755)
        r = run("demo-library", os.path.join(ro, "demo"),
                prefix=(setpriv, "--reuid=65534", "--regid=65534", "--clear-groups"))
        check("a read-only folder exits 1 (as nobody)", r.returncode == 1,
              "%d %s" % (r.returncode, r.stderr))
        check("a read-only folder: an error naming it, no crash",
              "read-only" in r.stderr and "error" in r.stderr, r.stderr)
        check("a read-only folder: nothing written", os.listdir(ro) == [])

    # eval on the generated library.
    r = run("eval", *clips, "--truth", out, "--json", "-")
    check("eval exits 0 (every clip scored)", r.returncode == 0, r.stderr)
    doc = json.loads(r.stdout)
    rows = {os.path.basename(row["clip"]): row for row in doc["clips"]}
    check("one row per clip", len(rows) == len(clips))
    for name, row in rows.items():
        check(name + ": P, R, F in [0, 1]",
              all(0.0 <= row[k] <= 1.0 for k in ("precision", "recall", "f")), str(row))
        check(name + ": pairs within tolerance",
              all(abs(d - t) < row["tolerance"] for d, t in row["pairs"]))
    walks = ["walk_slow.bvh", "walk.bvh", "walk_fast.bvh", "sneak.bvh", "sneak_fast.bvh",
             "cmu_walk.amc", "mixamo_walk.bvh"]
    for w in walks:
        check(w + ": F >= 0.9 on a generated walk", rows[w]["f"] >= 0.9, str(rows[w]["f"]))
    for copy in ("walk_z_up.bvh", "walk_x100.bvh"):
        check(copy + ": the same keyposes as walk.bvh",
              rows[copy]["pairs"] == rows["walk.bvh"]["pairs"], "%s vs %s" % (
                  rows[copy]["pairs"], rows["walk.bvh"]["pairs"]))
    check("mean F over the library >= 0.6", doc["mean"]["f"] >= 0.6, str(doc["mean"]))
finally:
    shutil.rmtree(tmp, ignore_errors=True)
finish()
