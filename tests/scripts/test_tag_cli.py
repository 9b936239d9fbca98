#!/usr/bin/env python3
"""End-to-end tests of curating from the command line (issue 17): `keypose-cli tag` (ratings,
colour labels, tags) and `keypose-cli list --tag / --rating-min / --label` on a temporary copy
of shared clips. What is expected is the set the test tagged, computed here; library.db is read
back with Python's own sqlite3. Also: two `tag` processes at once on one clip (both land), bad
arguments (exit 2, nothing stored), and a read-only library as an unprivileged user.

    test_tag_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure; prints 'N passed, 0 failed' at the end."""
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
from cli_check import check, clip, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)
NOBODY = 65534
CLIPS = ["bvh/07_01.bvh", "bvh/07_02.bvh", "bvh/07_03.bvh", "bvh/05_20.bvh", "bvh/09_01.bvh"]
LABELS = ("none", "red", "yellow", "green", "blue", "purple")


def listed(lib, *extra):
    r = run("list", lib, "--json", "-", *extra)
    check("list --json %s exits 0" % " ".join(extra), r.returncode == 0, r.stderr)
    return {c["path"]: c for c in json.loads(r.stdout)["clips"]}


def db_rows(lib):
    """(rating, label, sorted lower-cased tags) per path, read straight from library.db."""
    con = sqlite3.connect(os.path.join(lib, ".keypose", "library.db"))
    try:
        out = {}
        for cid, path, rating, label in con.execute("SELECT id, rel_path, rating, label FROM clips"):
            tags = [t for (t,) in con.execute("SELECT tag FROM tags WHERE clip_id = ?", (cid,))]
            out[path] = (rating, label, sorted(t.lower() for t in tags))
        return out
    finally:
        con.close()


tmp = tempfile.mkdtemp(prefix="keypose-tag-cli-")
os.chmod(tmp, 0o755)
try:
    lib = os.path.join(tmp, "lib")
    for rel in CLIPS:
        os.makedirs(os.path.dirname(os.path.join(lib, rel)), exist_ok=True)
        shutil.copy(clip(rel), os.path.join(lib, rel))
    for d, dirs, files in os.walk(lib):
        os.chmod(d, 0o755)
        for f in files:
            os.chmod(os.path.join(d, f), 0o644)
    r = run("index", lib, "--jobs", "2")
    check("index exits 0", r.returncode == 0, r.stderr)

    # What the test sets, and the state it expects (kept here, independently of the program).
    want = {c: {"rating": 0, "label": "none", "tags": set()} for c in CLIPS}

    def tag(*args):
        r = run("tag", lib, *args)
        check("tag %s exits 0" % " ".join(args), r.returncode == 0, r.stdout + r.stderr)
        return r

    a, b, c, d, e = CLIPS
    tag(a, b, "--add", "walk", "--rating", "3")
    for x in (a, b):
        want[x]["rating"] = 3
        want[x]["tags"].add("walk")
    tag("07_03.bvh", "--rating", "5", "--label", "red")  # a unique file name addresses a clip
    want[c].update(rating=5, label="red")
    tag(b, "--label", "blue", "--add", "  Heel strike ", "--add", "ground")
    want[b]["label"] = "blue"
    want[b]["tags"] |= {"Heel strike", "ground"}
    tag(d, "--add", "WALK", "--rating", "1", "--label", "purple")  # the same tag as "walk"
    want[d].update(rating=1, label="purple")
    want[d]["tags"].add("WALK")
    r = tag(a, "--add", "Walk")  # a clip that has it in another case keeps one row
    check("tag prints the clip's state", "bvh/07_01.bvh\t★★★☆☆ none\ttags: walk" in r.stdout, r.stdout)
    tag(b, "--remove", "GROUND")  # removed in any case
    want[b]["tags"].discard("ground")
    r = tag(e)  # no option: shows it
    check("tag with no option prints no stars, no label, no tags",
          r.stdout == "bvh/09_01.bvh\t☆☆☆☆☆ none\ttags:\n", repr(r.stdout))

    def lower(tags):
        return sorted(t.lower() for t in tags)

    clips = listed(lib)
    for x in CLIPS:
        got = clips[x]
        check("list %s: rating, label, tags as tagged" % x,
              (got["rating"], got["label"], lower(got["tags"])) ==
              (want[x]["rating"], want[x]["label"], lower(want[x]["tags"])), str(got))
    check("list keeps the spelling given", clips[b]["tags"] == ["Heel strike", "walk"],
          str(clips[b]["tags"]))
    stored = db_rows(lib)
    check("library.db holds exactly what was tagged (read by sqlite3)",
          stored == {x: (want[x]["rating"], want[x]["label"], lower(want[x]["tags"])) for x in CLIPS},
          str(stored))

    # Each filter against the set computed here.
    def expect(args, pred, name):
        got = set(listed(lib, *args))
        exp = {x for x in CLIPS if pred(want[x])}
        check("list %s = %s" % (" ".join(args), name), got == exp, "%s != %s" % (sorted(got), sorted(exp)))
        return exp

    has = lambda t: (lambda w: t.lower() in lower(w["tags"]))  # noqa: E731
    expect(("--tag", "walk"), has("walk"), "the clips tagged walk in any case")
    expect(("--tag", "heel STRIKE "), has("heel strike"), "the clip tagged Heel strike")
    expect(("--tag", "nothing"), lambda w: False, "none")
    for n in range(0, 6):
        expect(("--rating-min", str(n)), lambda w, n=n: w["rating"] >= n, "rated ≥ %d" % n)
    for label in LABELS:
        expect(("--label", label), lambda w, label=label: w["label"] == label, "label " + label)
    both = expect(("--tag", "walk", "--rating-min", "3"),
                  lambda w: has("walk")(w) and w["rating"] >= 3, "walk and ≥ 3 stars")
    check("the combined filter is not empty", both == {a, b}, str(both))
    r = run("list", lib, "--rating-min", "3")
    rows = [l for l in r.stdout.splitlines() if not l.startswith("\t")]
    check("text list --rating-min 3: one row per rated clip",
          sorted(l.split("\t")[0] for l in rows) == sorted([a, b, c]), r.stdout)
    check("text list shows stars, label and tags",
          any(l.startswith(b + "\t") and l.endswith("\t★★★☆☆ blue\ttags: Heel strike, walk") for l in rows),
          r.stdout)

    # Refused with exit 2 and a message, nothing stored.
    before = db_rows(lib)
    for args, says in ((("nope.bvh", a, "--rating", "4"), "no such clip"),
                       ((a, "--rating", "6"), "0 to 5"),
                       ((a, "--rating", "-1"), "0 to 5"),
                       ((a, "--label", "orange"), "expected a colour label"),
                       ((a, "--add", "a,b"), "comma"),
                       ((a, "--add", "two\nlines"), "line break"),
                       ((a, "--add", "   "), "empty")):
        r = run("tag", lib, *args)
        check("tag %r: exit 2, says %r" % (args, says),
              r.returncode == 2 and says in r.stderr and "error" in r.stderr, r.stderr)
    r = run("list", lib, "--label", "pink")
    check("list --label pink: exit 2", r.returncode == 2 and "expected a colour label" in r.stderr, r.stderr)
    r = run("list", lib, "--rating-min", "9")
    check("list --rating-min 9: exit 2", r.returncode == 2 and "0 to 5" in r.stderr, r.stderr)
    check("nothing stored by the refused commands", db_rows(lib) == before)

    # Two `tag` processes at once on one clip, many tag rows each (one transaction per --add):
    # every tag of both lands, and each process's rating/label write lands on its column.
    rounds, per = 4, 40
    for k in range(rounds):
        p1 = ["tag", lib, e, "--rating", "2"] + [x for i in range(per) for x in ("--add", "p%d-a%d" % (k, i))]
        p2 = ["tag", lib, e, "--label", "green"] + [x for i in range(per) for x in ("--add", "p%d-b%d" % (k, i))]
        procs = [subprocess.Popen([CLI, *args[0:]], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for args in (p1, p2)]
        outs = [p.communicate(timeout=120) for p in procs]
        check("round %d: both tag processes exit 0" % k, all(p.returncode == 0 for p in procs),
              str([o[1] for o in outs]))
    expected = {"p%d-%s%d" % (k, w, i) for k in range(rounds) for w in "ab" for i in range(per)}
    got = listed(lib)[e]
    check("two writers on one clip: all %d tags present" % len(expected), set(got["tags"]) == expected,
          "missing %s" % sorted(expected - set(got["tags"]))[:5])
    check("two writers: rating of one and label of the other both kept",
          got["rating"] == 2 and got["label"] == "green", str(got))

    # A read-only library, for real: as an unprivileged user (CI runs as root).
    if os.geteuid() == 0 and shutil.which("setpriv"):
        prefix = ("setpriv", "--reuid=%d" % NOBODY, "--regid=%d" % NOBODY, "--clear-groups")
        before = db_rows(lib)
        db = os.path.join(lib, ".keypose")
        r = run("tag", lib, "--db", db, a, "--add", "intruder", prefix=prefix)
        check("read-only library as nobody: exit 2 and says read-only",
              r.returncode == 2 and "read-only" in r.stderr and "nothing was changed" in r.stderr,
              r.stdout + r.stderr)
        # A folder nobody may write but a library.db it could open: SQLite opens it read-only.
        shutil.copytree(lib, os.path.join(tmp, "ro2"))
        ro2 = os.path.join(tmp, "ro2")
        os.chown(os.path.join(ro2, ".keypose"), NOBODY, NOBODY)
        r = run("tag", ro2, "--db", os.path.join(ro2, ".keypose"), a, "--rating", "5", prefix=prefix)
        check("read-only library.db as nobody: exit 2, names library.db, says read-only",
              r.returncode == 2 and "library.db: error:" in r.stderr and "read-only" in r.stderr,
              r.stderr)
        r = run("list", ro2, "--db", os.path.join(ro2, ".keypose"), "--rating-min", "3", prefix=prefix)
        check("…while list still reads it", r.returncode == 0 and a in r.stdout, r.stderr)
        check("nothing stored by nobody", db_rows(lib) == before and db_rows(ro2) == before)
    else:
        print("skip: read-only case needs root to switch to an unprivileged user")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
finish()
