#!/usr/bin/env python3
"""End-to-end tests of the library sub-commands of keypose-cli (index, list, edit, similar,
forget, truth, and eval/compare --library) on temporary copies of the shared clips: the read-only folder as an unprivileged user,
two processes on one library at once, and a SIGKILL in the middle of 200 scripted edits.

    test_library_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure; prints 'N passed, 0 failed' at the end."""
import json
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
from cli_check import TRUTH, check, clip, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)
NOBODY = 65534


def summary(text):
    m = re.search(r"(\d+) new, (\d+) changed, (\d+) unchanged, (\d+) moved, (\d+) missing, "
                  r"(\d+) failed; (\d+) analysed", text)
    check("summary line", m is not None, text)
    keys = ("new", "changed", "unchanged", "moved", "missing", "failed", "analysed")
    return dict(zip(keys, map(int, m.groups())))


def copy_library(dest):
    if not os.path.isdir(os.path.join(MOCAP, "bvh")):
        print("missing real clips in", MOCAP)
        sys.exit(1)  # never a skip: the data is part of the test
    shutil.copytree(MOCAP, dest)
    for d, dirs, files in os.walk(dest):
        os.chmod(d, 0o755)
        for f in files:
            os.chmod(os.path.join(d, f), 0o644)
    return sum(f.lower().endswith((".bvh", ".amc")) for _, _, fs in os.walk(dest) for f in fs)


def listed(lib, *extra):
    r = run("list", lib, "--json", "-", *extra)
    check("list --json exits 0", r.returncode == 0, r.stderr)
    return {c["path"]: c for c in json.loads(r.stdout)["clips"]}


tmp = tempfile.mkdtemp(prefix="keypose-library-cli-")
os.chmod(tmp, 0o755)
try:
    lib = os.path.join(tmp, "lib")
    n = copy_library(lib)

    # Index, then again with nothing changed.
    r = run("index", lib, "--jobs", "2")
    check("index exits 0", r.returncode == 0, r.stderr)
    s = summary(r.stdout)
    check("every clip new and analysed", s["new"] == n and s["analysed"] == n, r.stdout)
    check("index made DIR/.keypose", os.path.exists(os.path.join(lib, ".keypose", "library.db")))
    r = run("index", lib)
    s = summary(r.stdout)
    check("re-index analyses nothing", s["unchanged"] == n and s["analysed"] == 0, r.stdout)
    check("no progress bar off a terminal", r.stderr == "", r.stderr)

    clips = listed(lib)
    check("list has every clip", len(clips) == n)
    walk = clips["bvh/07_01.bvh"]
    for key in ("id", "path", "format", "frames", "fps", "duration", "joints", "layout",
                "keyposes", "automatic_keyposes", "edited", "edits", "missing", "problem"):
        check("list field " + key, key in walk)
    ref = json.loads(run("analyze", os.path.join(lib, "bvh/07_01.bvh"), "--json", "-").stdout)
    check("list keyposes = analyze keyposes",
          walk["keyposes"] == [k["frame"] for k in ref["keyposes"]], str(walk["keyposes"]))

    # Edits from the command line.
    auto = walk["keyposes"]
    r = run("edit", lib, "bvh/07_01.bvh", "--add", "3", "5", "--remove", str(auto[0]))
    check("edit exits 0", r.returncode == 0, r.stderr)
    after = listed(lib)["bvh/07_01.bvh"]
    check("edit applied", after["keyposes"] == sorted([3, 5] + auto[1:]), str(after["keyposes"]))
    check("edit recorded", after["edits"] == {"added": [3, 5], "removed": [auto[0]]} and after["edited"])
    r = run("edit", lib, "07_01.bvh", "--export", "-")
    side = os.path.join(lib, "bvh/07_01.bvh.keypose.json")
    check("export writes the sidecar", r.returncode == 0 and os.path.exists(side), r.stderr)
    with open(side) as fh:
        doc = json.load(fh)
    check("sidecar holds the edits", doc["added"] == [3, 5] and doc["removed"] == [auto[0]])
    os.remove(side)
    r = run("edit", lib, "bvh/07_01.bvh", "--reset")
    check("reset drops the edits", listed(lib)["bvh/07_01.bvh"]["keyposes"] == auto)
    r = run("edit", lib, "nope.bvh", "--add", "1")
    check("unknown clip: exit 2", r.returncode == 2 and "no such clip" in r.stderr, r.stderr)

    # Similar poses.
    r = run("similar", lib, "bvh/07_01.bvh:%d" % auto[1], "--top", "5", "--json", "-")
    check("similar exits 0", r.returncode == 0, r.stderr)
    m = json.loads(r.stdout)["matches"]
    check("own pose first", m[0]["clip"] == "bvh/07_01.bvh" and m[0]["frame"] == auto[1]
          and m[0]["distance"] == 0, str(m[0]))
    check("ranked by distance", [x["distance"] for x in m] == sorted(x["distance"] for x in m))
    # Issue 17's options, against the full ranking filtered by hand (a second path).
    r = run("similar", lib, "bvh/07_01.bvh:%d" % auto[1], "--top", "1000000", "--json", "-")
    full = json.loads(r.stdout)["matches"]
    check("the full ranking holds the query's clip several times",
          sum(x["clip"] == "bvh/07_01.bvh" for x in full) == len(auto), str(len(full)))
    nearest = {}
    for x in full:
        if x["clip"] != "bvh/07_01.bvh" and x["clip"] not in nearest:
            nearest[x["clip"]] = x  # full is sorted: the first of a clip is its nearest
    byhand = sorted(nearest.values(), key=lambda x: (x["distance"], x["id"], x["frame"]))[:7]
    r = run("similar", lib, "bvh/07_01.bvh:%d" % auto[1], "--top", "7", "--exclude-clip",
            "--best-per-clip", "--json", "-")
    check("similar --exclude-clip --best-per-clip exits 0", r.returncode == 0, r.stderr)
    doc = json.loads(r.stdout)
    m = doc["matches"]
    check("--top 7 gives 7", len(m) == 7, str(len(m)))
    check("--exclude-clip: nothing from the query's clip",
          all(x["clip"] != "bvh/07_01.bvh" for x in m), str(m))
    check("--best-per-clip: each clip once", len({x["clip"] for x in m}) == len(m), str(m))
    check("the same as the full ranking filtered by hand",
          [(x["clip"], x["frame"]) for x in m] == [(x["clip"], x["frame"]) for x in byhand],
          str(m) + " vs " + str(byhand))
    check("the options are in the JSON", doc["exclude_clip"] and doc["best_per_clip"])
    r = run("similar", lib, "bvh/07_01.bvh:%d" % auto[1], "--top", "3", "--exclude-clip")
    lines = r.stdout.strip().splitlines()
    check("text output: 3 lines, none of the query's clip",
          len(lines) == 3 and not any("07_01.bvh" in ln for ln in lines), r.stdout)
    r = run("similar", lib, "bvh/07_01.bvh:x")
    check("bad CLIP:FRAME: exit 2", r.returncode == 2, r.stderr)

    # Thumbnails of a library (GUI builds only): a folder per clip, one PNG per keypose after edits.
    if "thumbnails" in run("--help").stdout:
        small = os.path.join(tmp, "small")
        os.makedirs(os.path.join(small, "walks"))
        for rel in ("bvh/07_01.bvh", "bvh/05_20.bvh"):
            shutil.copy(os.path.join(lib, rel), os.path.join(small, "walks"))
        run("index", small)
        run("edit", small, "07_01.bvh", "--add", "10")
        kp = listed(small)["walks/07_01.bvh"]["keyposes"]
        out = os.path.join(tmp, "thumbs")
        xvfb = () if os.environ.get("DISPLAY") else ("xvfb-run", "-a", "-s", "-screen 0 1600x1000x24")
        r = run("thumbnails", "--library", small, "--out", out, "--size", "64x64", "--sheet", prefix=xvfb)
        check("thumbnails --library exits 0", r.returncode == 0, r.stderr)
        check("a folder per clip", sorted(os.listdir(os.path.join(out, "walks"))) == ["05_20", "07_01"])
        pngs = sorted(f for f in os.listdir(os.path.join(out, "walks", "07_01")) if f != "sheet.png")
        check("one PNG per keypose after edits", [int(f.split("_")[-1][:-4]) for f in pngs] == kp, str(pngs))
        check("contact sheet", os.path.exists(os.path.join(out, "walks", "07_01", "sheet.png")))

    # Delete one: missing, forget drops it.
    os.remove(os.path.join(lib, "bvh/02_01.bvh"))
    s = summary(run("index", lib).stdout)
    check("deleted file is missing", s["missing"] == 1 and s["unchanged"] == n - 1)
    check("list marks it missing", listed(lib)["bvh/02_01.bvh"]["missing"])
    r = run("forget", lib, "--all-missing")
    check("forget drops it", r.returncode == 0 and "bvh/02_01.bvh" not in listed(lib), r.stderr)

    # A bad file among good ones: listed, exit 0.
    with open(os.path.join(lib, "bvh/07_01.bvh"), "rb") as fh:
        head = fh.read(900)
    with open(os.path.join(lib, "bvh/zz_cut.bvh"), "wb") as fh:
        fh.write(head)
    r = run("index", lib)
    s = summary(r.stdout)
    check("bad file: exit 0, one failure", r.returncode == 0 and s["failed"] == 1, r.stdout)
    check("bad file listed with its error",
          re.search(r"failed: .*zz_cut\.bvh:\d+(:\d+)?: error: ", r.stdout) is not None, r.stdout)
    check("problem in list", listed(lib)["bvh/zz_cut.bvh"]["problem"] != "")

    # A damaged library.db: exit 2, a clear message, the file kept aside.
    dam = os.path.join(tmp, "damaged")
    os.makedirs(dam)
    shutil.copy(os.path.join(lib, "bvh/07_02.bvh"), dam)
    run("index", dam)
    with open(os.path.join(dam, ".keypose", "library.db"), "r+b") as fh:
        fh.seek(0)
        fh.write(b"garbage!" * 64)
    r = run("index", dam)
    check("damaged library: exit 2", r.returncode == 2, r.stdout + r.stderr)
    check("damaged library: says so", "damaged" in r.stderr and "moved to" in r.stderr, r.stderr)
    check("damaged file kept aside",
          any(f.startswith("library.db.damaged-") for f in os.listdir(os.path.join(dam, ".keypose"))))

    # The read-only folder, as an unprivileged user: the index goes to the per-user folder.
    if os.geteuid() == 0:
        ro = os.path.join(tmp, "readonly")
        shutil.copytree(os.path.join(lib, "asf-amc"), ro, ignore=shutil.ignore_patterns(".keypose"))
        for d, dirs, files in os.walk(ro):
            os.chmod(d, 0o555)
        xdg = os.path.join(tmp, "xdg")
        os.makedirs(xdg)
        os.chown(xdg, NOBODY, NOBODY)
        env = dict(os.environ, XDG_DATA_HOME=xdg, HOME="/nonexistent")
        prefix = ("setpriv", "--reuid=%d" % NOBODY, "--regid=%d" % NOBODY, "--clear-groups")
        r = run("index", ro, env=env, prefix=prefix)
        check("read-only as nobody: exit 0", r.returncode == 0, r.stdout + r.stderr)
        check("read-only: says where", "not writable" in r.stdout, r.stdout)
        check("read-only: nothing written beside the clips", not os.path.exists(os.path.join(ro, ".keypose")))
        dbs = [os.path.join(d, f) for d, _, fs in os.walk(xdg) for f in fs if f == "library.db"]
        check("read-only: index in $XDG_DATA_HOME/keypose/libraries/<hash>",
              len(dbs) == 1 and "/keypose/libraries/" in dbs[0], str(dbs))
        r = run("list", ro, "--json", "-", env=env, prefix=prefix)
        check("read-only: list finds it", r.returncode == 0 and
              all(c["analysed"] for c in json.loads(r.stdout)["clips"]), r.stderr)
    else:
        print("skip: read-only case needs root to switch to an unprivileged user")

    # Two processes on one library at once (two indexers and an editor): no corruption, no
    # "database is locked".
    both = os.path.join(tmp, "both")
    copy_library(both)
    script = "".join("bvh/07_01.bvh +%d\n" % f for f in range(1, 60))
    procs = [subprocess.Popen([CLI, "index", both, "--jobs", "1"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    editor = subprocess.Popen([CLI, "edit", both, "--script", "-"], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # The clip must be known to the editor: wait for one indexer's first transaction.
    out = [p.communicate(timeout=300) for p in procs]
    eout = editor.communicate(script, timeout=300)
    for i, (p, (o, e)) in enumerate(zip(procs, out)):
        check("concurrent index %d exits 0" % i, p.returncode == 0, o + e)
        check("concurrent index %d: no 'locked'" % i, "locked" not in (o + e), o + e)
    check("concurrent editor exits 0", editor.returncode == 0, eout[1])
    check("concurrent editor: every edit acknowledged", eout[0].count("ok ") == 59, eout[0][-300:])
    db = sqlite3.connect(os.path.join(both, ".keypose", "library.db"))
    check("concurrent: integrity ok", db.execute("PRAGMA integrity_check").fetchone()[0] == "ok")
    db.close()
    s = summary(run("index", both).stdout)
    check("concurrent: every clip indexed once", s["unchanged"] == n and s["new"] == 0 and
          s["analysed"] == 0, str(s))

    # SIGKILL during 200 scripted edits: every acknowledged edit is there, integrity ok.
    long_clip = listed(both)["asf-amc/13_17.amc"]
    frames = [f for f in range(1, long_clip["frames"]) if f not in long_clip["keyposes"]][:200]
    editor = subprocess.Popen([CLI, "edit", both, "--script", "-"], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    editor.stdin.write("".join("asf-amc/13_17.amc +%d\n" % f for f in frames).encode())
    editor.stdin.close()
    acknowledged = []
    while len(acknowledged) < 100:
        line = editor.stdout.readline().decode()
        check("editor answers", line.startswith("ok "), line)
        acknowledged.append(frames[int(line.split()[1]) - 1])
    os.kill(editor.pid, signal.SIGKILL)
    editor.wait()
    check("editor was killed mid-way", editor.returncode == -signal.SIGKILL)
    path = os.path.join(both, ".keypose", "library.db")
    db = sqlite3.connect(path)
    check("after SIGKILL: integrity ok", db.execute("PRAGMA integrity_check").fetchone()[0] == "ok")
    stored = {f for (f,) in db.execute(
        "SELECT frame FROM edits WHERE clip_id = ? AND keypose = 1", (long_clip["id"],))}
    db.close()
    check("after SIGKILL: every acknowledged edit stored", set(acknowledged) <= stored,
          str(sorted(set(acknowledged) - stored)[:10]))
    print("  (%d edits acknowledged, %d stored when killed)" % (len(acknowledged), len(stored)))
    check("killed before the 200th edit", len(stored) < 200, str(len(stored)))
    check("after SIGKILL: the library opens", run("list", both).returncode == 0)

    # Ground truth stored in library.db: imported, printed, used by eval/compare --library,
    # exported, removed. The clip copies have no truth file beside them.
    walk = os.path.join(lib, "bvh", "07_01.bvh")
    r = run("truth", lib, "bvh/07_01.bvh")
    check("truth: none stored yet is an error", r.returncode == 2 and "no ground truth" in r.stderr,
          r.stderr)
    r = run("truth", lib, "bvh/07_01.bvh", "--import", os.path.join(TRUTH, "07_01.bvh.truth.json"))
    check("truth --import exits 0", r.returncode == 0, r.stderr)
    with open(os.path.join(TRUTH, "07_01.bvh.truth.json")) as fh:
        shipped = json.load(fh)
    r = run("truth", lib, "07_01.bvh")
    check("truth prints what was imported", r.returncode == 0
          and json.loads(r.stdout)["frames"] == shipped["frames"], r.stdout + r.stderr)
    by_file = run("eval", walk, "--truth", TRUTH, "--json", "-")
    by_library = run("eval", walk, "--library", lib, "--json", "-")
    check("eval --library exits 0", by_library.returncode == 0, by_library.stderr)
    a, b = json.loads(by_file.stdout)["clips"][0], json.loads(by_library.stdout)["clips"][0]
    check("eval --library scores as eval --truth does",
          (a["precision"], a["recall"], a["f"], a["pairs"]) == (b["precision"], b["recall"], b["f"], b["pairs"]))
    check("eval --library says the truth came from library.db", "library.db" in b["truth_file"], b["truth_file"])
    check("without --library the clip has no truth", run("eval", walk).returncode != 0)
    r = run("compare", walk, "--library", lib, "--json", "-")
    check("compare --library exits 0", r.returncode == 0, r.stderr)
    out = os.path.join(tmp, "exported.truth.json")
    r = run("truth", lib, "07_01.bvh", "--export", out)
    with open(out) as fh:
        exported = json.load(fh)
    check("truth --export writes the stored truth",
          r.returncode == 0 and exported["frames"] == shipped["frames"]
          and exported["category"] == shipped["category"], r.stderr)
    r = run("truth", lib, "07_01.bvh", "--remove")
    check("truth --remove exits 0", r.returncode == 0, r.stderr)
    check("after --remove nothing is stored", run("truth", lib, "07_01.bvh").returncode == 2)
    r = run("eval", walk, "--library", tmp)
    check("--library on a folder that is not indexed: exit 2, says so",
          r.returncode == 2 and "not an indexed library" in r.stderr, r.stderr)
    bad = os.path.join(tmp, "bad.truth.json")
    with open(bad, "w") as fh:
        fh.write('{"format": "keypose-truth", "version": 1, "frames": [3, 1,\n')
    r = run("truth", lib, "07_01.bvh", "--import", bad)
    check("a malformed truth file: exit 2 with file:line", r.returncode == 2 and "bad.truth.json:" in r.stderr,
          r.stderr)
finally:
    shutil.rmtree(tmp, ignore_errors=True)

finish()
