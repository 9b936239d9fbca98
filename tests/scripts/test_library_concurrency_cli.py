#!/usr/bin/env python3
"""Concurrent use of one library by several keypose-cli processes (issue 14): nothing is ever set
aside as damaged, no acknowledged edit is lost, the databases stay intact.

    test_library_concurrency_cli.py PATH/TO/keypose-cli

1. Two `list` loops on one library with 200 stored edits (the issue: a healthy library.db was
   renamed aside and every edit lost).
2. Two `edit --script` processes on one clip, 250 lines each (the issue: 250 of 500
   acknowledged edits lost, each replaced the clip's whole set).
0. A disk full (RLIMIT_FSIZE 1 kB) while creating the library leaves no library.db (main: a
   0-byte one that the next run called damaged); `--db` on a foreign SQLite file is refused
   with the file unchanged (main: Keypose's tables added to it).
3. A soak for KEYPOSE_SOAK_SECONDS (default 60 under CI=true, else 20): list loops, edit
   writers on one clip and on another, an index loop with a touched clip, truth imports; then
   nothing set aside, every acknowledged ("ok N") edit in `list --json`, integrity_check ok.

Every process is bounded (timeouts); exits non-zero on the first failure."""
import json
import os
import resource
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from cli_check import TRUTH, check, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)
CLIPS = ["bvh/05_20.bvh", "bvh/07_01.bvh", "bvh/07_02.bvh", "bvh/02_01.bvh"]
SOAK = float(os.environ.get("KEYPOSE_SOAK_SECONDS")
             or (60 if os.environ.get("CI") == "true" else 20))


def make_library(dest):
    for rel in CLIPS:
        src = os.path.join(MOCAP, rel)
        if not os.path.exists(src):
            print("missing real clip", src)
            sys.exit(1)  # never a skip: the data is part of the test
        os.makedirs(os.path.dirname(os.path.join(dest, rel)), exist_ok=True)
        shutil.copyfile(src, os.path.join(dest, rel))
    r = run("index", dest, "--jobs", "2")
    check("index exits 0", r.returncode == 0, r.stderr)


def listed(lib):
    r = run("list", lib, "--json", "-")
    check("list --json exits 0", r.returncode == 0, r.stderr)
    return {c["path"]: c for c in json.loads(r.stdout)["clips"]}


def aside(lib):
    return [f for f in os.listdir(os.path.join(lib, ".keypose")) if "damaged" in f]


def integrity(path):
    con = sqlite3.connect(path, timeout=30)
    try:
        return con.execute("PRAGMA integrity_check").fetchall()
    finally:
        con.close()


def free_frames(clip):
    """Frames of the clip that are not automatic keyposes: '+F' on them stores an override."""
    check("no edits on %s yet" % clip["path"], not clip["edited"])
    auto = set(clip["keyposes"])
    return [f for f in range(clip["frames"]) if f not in auto]


def acknowledged(stdout):
    return {int(line.split()[1]) for line in stdout.splitlines() if line.startswith("ok ")}


def expected_added(lines, acked):
    """The frames added after every acknowledged line, each frame its writer's last word."""
    state = {}
    for n, line in enumerate(lines, 1):
        if n in acked:
            _, op = line.split()
            state[int(op[1:])] = op[0] == "+"
    return {f for f, on in state.items() if on}


tmp = tempfile.mkdtemp(prefix="keypose-concurrency-cli-")
procs = []
def disk_full():
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes fail with EFBIG instead
    resource.setrlimit(resource.RLIMIT_FSIZE, (1024, 1024))


try:
    # 0. Disk full during creation; a foreign database given with --db.
    full = os.path.join(tmp, "full")
    os.makedirs(os.path.join(full, "bvh"))
    shutil.copyfile(os.path.join(MOCAP, CLIPS[1]), os.path.join(full, CLIPS[1]))
    r = subprocess.run([CLI, "index", full], capture_output=True, text=True, timeout=120,
                       preexec_fn=disk_full)
    check("disk full: index fails naming library.db",
          r.returncode == 2 and "library.db: error: cannot create" in r.stderr, r.stderr)
    left = os.listdir(os.path.join(full, ".keypose"))
    check("disk full: no library.db left", not any(f.startswith("library.db") for f in left),
          str(left))
    r = run("index", full)
    check("disk full: the next index makes the library", r.returncode == 0, r.stderr)
    check("disk full: nothing called damaged",
          "damaged" not in r.stderr and not aside(full), r.stderr)
    foreign = os.path.join(tmp, "foreign")
    os.makedirs(foreign)
    con = sqlite3.connect(os.path.join(foreign, "library.db"))
    con.execute("CREATE TABLE photos(id INTEGER PRIMARY KEY, path TEXT)")
    con.execute("INSERT INTO photos(path) VALUES('a.jpg')")
    con.commit()
    con.close()
    before = open(os.path.join(foreign, "library.db"), "rb").read()
    r = run("index", full, "--db", foreign)
    check("--db foreign: refused", r.returncode == 2
          and "is not a Keypose library (application id 0x00000000" in r.stderr, r.stderr)
    check("--db foreign: unchanged, no WAL",
          open(os.path.join(foreign, "library.db"), "rb").read() == before
          and sorted(os.listdir(foreign)) in (["library.db"], ["library.db", "open.lock"]),
          str(os.listdir(foreign)))

    # 1. Two list loops on one library (readers racing the last connection's checkpoint).
    lib = os.path.join(tmp, "lib")
    make_library(lib)
    clips = listed(lib)
    target = clips["bvh/05_20.bvh"]
    frames = free_frames(target)[:200]
    script = os.path.join(tmp, "edits.txt")
    with open(script, "w") as f:
        f.writelines("bvh/05_20.bvh +%d\n" % fr for fr in frames)
    r = run("edit", lib, "--script", script)
    check("200 edits stored", r.returncode == 0 and len(acknowledged(r.stdout)) == 200, r.stderr)
    loop = "for i in $(seq 100); do \"$0\" list \"$1\" >/dev/null 2>>\"$2\" || echo rc$? >>\"$2\"; done"
    errs = [os.path.join(tmp, "list%d.err" % i) for i in range(2)]
    loops = [subprocess.Popen(["sh", "-c", loop, CLI, lib, e]) for e in errs]
    procs += loops
    for p in loops:
        p.wait(timeout=600)
    errors = "".join(open(e).read() for e in errs)
    check("two list loops: nothing set aside", aside(lib) == [], str(aside(lib)) + errors)
    check("two list loops: every run succeeded", errors == "", errors[:2000])
    added = set(listed(lib)["bvh/05_20.bvh"]["edits"]["added"])
    check("two list loops: every edit still there", added == set(frames),
          "%d of 200" % len(added & set(frames)))

    # 2. Two edit --script writers on one clip: every acknowledged edit is kept.
    run("edit", lib, "bvh/05_20.bvh", "--reset")
    free = free_frames(listed(lib)["bvh/05_20.bvh"])
    check("enough free frames", len(free) >= 500, str(len(free)))
    lines = [["bvh/05_20.bvh +%d" % fr for fr in free[w:500:2]] for w in range(2)]
    files = []
    for w in range(2):
        files.append(os.path.join(tmp, "writer%d.txt" % w))
        with open(files[-1], "w") as f:
            f.write("\n".join(lines[w]) + "\n")
    writers = [subprocess.Popen([CLI, "edit", lib, "--script", fp], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True) for fp in files]
    procs += writers
    outs = [p.communicate(timeout=300) for p in writers]
    check("both writers exit 0", all(p.returncode == 0 for p in writers),
          outs[0][1] + outs[1][1])
    want = set()
    for w in range(2):
        want |= expected_added(lines[w], acknowledged(outs[w][0]))
    added = set(listed(lib)["bvh/05_20.bvh"]["edits"]["added"])
    check("two writers: 500 acknowledged", len(want) == 500, str(len(want)))
    check("two writers: every acknowledged edit present", want <= added,
          "%d of %d lost" % (len(want - added), len(want)))

    # 3. Soak: readers, writers on one clip and another, an index, truth imports, at once.
    run("edit", lib, "bvh/05_20.bvh", "--reset")
    now = listed(lib)
    writer_plan = [("bvh/05_20.bvh", 0), ("bvh/05_20.bvh", 1), ("bvh/07_02.bvh", 0)]
    deadline = time.monotonic() + SOAK
    soakers = []
    for i in range(2):
        soakers.append(subprocess.Popen(
            ["sh", "-c", "while [ ! -e \"$2\" ]; do \"$0\" list \"$1\" --json - >/dev/null "
             "|| exit 3; done", CLI, lib, os.path.join(tmp, "stop")]))
    soakers.append(subprocess.Popen(
        ["sh", "-c", "while [ ! -e \"$2\" ]; do touch \"$1/bvh/07_01.bvh\"; \"$0\" index \"$1\" "
         "--jobs 1 >/dev/null || exit 3; done", CLI, lib, os.path.join(tmp, "stop")]))
    truth = os.path.join(TRUTH, "02_01.bvh.truth.json")
    soakers.append(subprocess.Popen(
        ["sh", "-c", "while [ ! -e \"$2\" ]; do \"$0\" truth \"$1\" bvh/02_01.bvh --import \"$3\" "
         ">/dev/null || exit 3; done", CLI, lib, os.path.join(tmp, "stop"), truth]))
    procs += soakers
    editors = []
    for clip_path, parity in writer_plan:
        p = subprocess.Popen([CLI, "edit", lib, "--script", "-"], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             bufsize=1)
        procs.append(p)
        editors.append((p, clip_path, free_frames(now[clip_path])[parity::2][:300], []))
    step = 0
    while time.monotonic() < deadline:
        for p, clip_path, pool, sent in editors:
            fr = pool[step % len(pool)]
            op = "-" if (step // len(pool)) % 2 else "+"  # add them all, then remove, …
            line = "%s %s%d" % (clip_path, op, fr)
            p.stdin.write(line + "\n")
            sent.append(line)
            p.stdout.readline()  # its "ok N": one line in flight per writer
        step += 1
    open(os.path.join(tmp, "stop"), "w").close()
    results = []
    for p, clip_path, pool, sent in editors:
        out, err = p.communicate(timeout=120)
        results.append((p.returncode, err))
    for p in soakers:
        p.wait(timeout=300)
    check("soak: writers exit 0", all(rc == 0 for rc, _ in results), str(results)[:2000])
    check("soak: readers, index and truth loops never failed",
          all(p.returncode == 0 for p in soakers), str([p.returncode for p in soakers]))
    check("soak: nothing set aside", aside(lib) == [], str(aside(lib)))
    final = listed(lib)
    for clip_path in ("bvh/05_20.bvh", "bvh/07_02.bvh"):
        want = set()
        for p, c, pool, sent in editors:
            if c == clip_path:  # every line sent was acknowledged: stdin closed, exit 0
                want |= expected_added(sent, set(range(1, len(sent) + 1)))
        added = set(final[clip_path]["edits"]["added"])
        check("soak: %s has every acknowledged edit (%d lines)" % (clip_path, step),
              added == want, "missing %d, extra %d" % (len(want - added), len(added - want)))
    r = run("truth", lib, "bvh/02_01.bvh", "--export", "-")
    check("soak: the imported truth is stored",
          r.returncode == 0 and json.loads(r.stdout)["frames"]
          == json.load(open(truth))["frames"], r.stderr)
    for name in ("library.db", "cache.db"):
        rows = integrity(os.path.join(lib, ".keypose", name))
        check("soak: %s integrity_check ok" % name, rows == [("ok",)], str(rows)[:500])
finally:
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait()
    shutil.rmtree(tmp, ignore_errors=True)
finish()
