#!/usr/bin/env python3
"""Hostile folders and names against the library sub-commands of keypose-cli (issue 14, part 2):
odd file names, FIFOs in place of clips and sidecars, SIGTERM during index, failures retried,
identical files renamed together, symlinks out of the library and in .keypose, the per-user
fallback folder another user made first, crafted rel_path rows, disk-full messages, no-op edits.
Real clips copied at test time; every command run with a bounded timeout (a hang is a failure).

    test_library_hostile.py PATH/TO/keypose-cli

Exits non-zero on the first failure; prints 'N passed, 0 failed' at the end."""
import json
import os
import re
import shutil
import signal
import sqlite3
import stat
import subprocess
import sys
import tempfile
import time
import cli_check
from cli_check import clip, configure, finish  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)
NOBODY = 65534
HANG = 60  # seconds: far beyond any of these commands; reaching it means a hang

KEEP_GOING = os.environ.get("KEYPOSE_KEEP_GOING") == "1"  # to see every failure on old code
_failed = []


def check(name, cond, detail=""):
    if KEEP_GOING and not cond:
        print("FAIL:", name, str(detail)[:400])
        _failed.append(name)
        return
    cli_check.check(name, cond, detail)


def run_section(section):
    try:
        section()
    except Exception as e:  # only with KEEP_GOING: a failed check can leave later steps no data
        if not KEEP_GOING:
            raise
        print("FAIL:", section.__name__, "stopped:", repr(e)[:300])
        _failed.append(section.__name__)



class Result:
    def __init__(self, rc, out, err, hung):
        self.returncode, self.stdout, self.stderr, self.hung = rc, out, err, hung


def run(*args, env=None, prefix=(), timeout=HANG, fifos=()):
    """keypose-cli with a timeout; on a hang the FIFOs are opened for writing (so a reader
    blocked on them gets end of file) and the process is killed."""
    p = subprocess.Popen([*prefix, CLI, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         env=env)
    try:
        out, err = p.communicate(timeout=timeout)
        hung = False
    except subprocess.TimeoutExpired:
        for f in fifos:
            try:
                os.close(os.open(f, os.O_WRONLY | os.O_NONBLOCK))
            except OSError:
                pass
        p.kill()
        out, err = p.communicate()
        hung = True
    dec = lambda b: b.decode("utf-8", "replace")
    return Result(p.returncode, dec(out), dec(err), hung)


def summary(text):
    m = re.search(r"(\d+) new, (\d+) changed, (\d+) unchanged, (\d+) moved, (\d+) missing, "
                  r"(\d+) failed; (\d+) analysed", text)
    check("summary line", m is not None, text)
    keys = ("new", "changed", "unchanged", "moved", "missing", "failed", "analysed")
    return dict(zip(keys, map(int, m.groups())))


def listed(lib, *extra, **kw):
    r = run("list", lib, "--json", "-", *extra, **kw)
    check("list --json exits 0", r.returncode == 0 and not r.hung, r.stderr)
    return {c["path"]: c for c in json.loads(r.stdout)["clips"]}


def make_library(dest, rels):
    """A library of real clips: rel in the shared folder → the same rel here."""
    os.makedirs(dest, exist_ok=True)
    os.chmod(dest, 0o755)
    for rel in rels:
        os.makedirs(os.path.join(dest, os.path.dirname(rel)), exist_ok=True)
        shutil.copy(clip(rel), os.path.join(dest, rel))
    for d, dirs, files in os.walk(dest):
        os.chmod(d, 0o755)
        for f in files:
            os.chmod(os.path.join(d, f), 0o644)
    return dest


def integrity(db):
    c = sqlite3.connect(db)
    try:
        return c.execute("PRAGMA integrity_check").fetchone()[0]
    finally:
        c.close()


def as_user(uid):
    return ("setpriv", "--reuid=%d" % uid, "--regid=%d" % uid, "--clear-groups")


tmp = tempfile.mkdtemp(prefix="keypose-hostile-")
os.chmod(tmp, 0o755)
root = os.geteuid() == 0
xvfb = () if os.environ.get("DISPLAY") else ("xvfb-run", "-a", "-s", "-screen 0 1600x1000x24")
HAVE_THUMBNAILS = "thumbnails" in run("--help").stdout


# ---- 1. Any name the filesystem allows: indexed, listed, opened ----
def section_1():
    names = os.path.join(tmp, "names")
    make_library(names, ["bvh/07_01.bvh"])
    long_name = "a" * 251 + ".bvh"  # 255 bytes: the longest name; its sidecar name is too long
    shutil.copy(clip("bvh/07_02.bvh"), os.path.join(names, long_name))
    bad_utf8 = b"bad\xff\xfe.bvh"
    shutil.copy(clip("bvh/05_20.bvh"), os.path.join(os.fsencode(names), bad_utf8))
    ctrl = "new\nline\tname.bvh"
    shutil.copy(clip("bvh/02_01.bvh"), os.path.join(names, ctrl))
    r = run("index", names)
    check("255-byte, non-UTF-8 and newline names: index exits 0", r.returncode == 0, r.stdout + r.stderr)
    s = summary(r.stdout)
    check("every odd name indexed and analysed", s["new"] == 4 and s["analysed"] == 4
          and s["failed"] == 0, r.stdout)
    r = run("list", names, "--json", "-")
    check("list --json with a non-UTF-8 name exits 0", r.returncode == 0, r.stderr)
    clips = {c["path"]: c for c in json.loads(r.stdout)["clips"]}
    check("the 255-byte name is listed, analysed", clips.get(long_name, {}).get("analysed"), str(list(clips)))
    check("the newline name is listed as it is in JSON", clips.get(ctrl, {}).get("analysed"))
    odd = [c for c in clips.values() if "path_bytes" in c]
    check("only the non-UTF-8 name has path_bytes", len(odd) == 1, str(odd))
    check("path_bytes holds the raw bytes in hex", odd[0]["path_bytes"] == bad_utf8.hex(), odd[0]["path_bytes"])
    check("its path shows U+FFFD for the bad bytes", odd[0]["path"] == "bad\ufffd\ufffd.bvh", repr(odd[0]["path"]))
    check("the non-UTF-8 clip is analysed", odd[0]["analysed"])
    r = run("list", names)
    rows = [l for l in r.stdout.splitlines() if not l.startswith("\t")]
    check("text list: one row per clip", r.returncode == 0 and len(rows) == 4, r.stdout)
    check("text list escapes newline and tab", any(l.startswith("new\\nline\\tname.bvh\t") for l in rows),
          r.stdout)
    r = run("edit", names, ctrl, "--add", "1")
    check("edit opens the clip named with a newline", r.returncode == 0, r.stderr)
    r = run("edit", names, long_name, "--export", "-")
    check("export beside a 255-byte name: an error naming the file, not a crash",
          r.returncode == 2 and "keypose.json" in r.stderr and not r.hung, r.stderr)


# ---- 2. FIFOs in place of clips and sidecars: errors, never hangs ----
def section_2():
    fifo_lib = make_library(os.path.join(tmp, "fifo"), ["bvh/07_01.bvh", "bvh/05_20.bvh", "bvh/07_02.bvh"])
    check("fifo library indexed", run("index", fifo_lib).returncode == 0)
    kp = listed(fifo_lib)
    extra = next(f for f in range(2, 400) if f not in kp["bvh/05_20.bvh"]["keyposes"])
    run("edit", fifo_lib, "bvh/05_20.bvh", "--add", str(extra))  # similar loads its file
    swapped = os.path.join(fifo_lib, "bvh", "05_20.bvh")
    os.remove(swapped)
    os.mkfifo(swapped)
    r = run("similar", fifo_lib, "bvh/07_01.bvh:%d" % kp["bvh/07_01.bvh"]["keyposes"][1],
            fifos=[swapped])
    check("similar with a FIFO in place of a clip finishes", not r.hung and r.returncode == 0,
          r.stderr)
    if HAVE_THUMBNAILS:
        r = run("thumbnails", "--library", fifo_lib, "--out", os.path.join(tmp, "fifo-out"),
                "--size", "32x32", prefix=xvfb, fifos=[swapped])
        check("thumbnails --library with a FIFO finishes", not r.hung, r.stderr)
        check("thumbnails: the FIFO clip is an error, the others written",
              r.returncode == 1 and re.search(r"05_20\.bvh: error: .*FIFO", r.stderr) is not None
              and os.path.isdir(os.path.join(tmp, "fifo-out", "bvh", "07_01")), r.stderr)
    r = run("analyze", swapped, fifos=[swapped])
    check("analyze FIFO.bvh: an error, not a hang",
          not r.hung and r.returncode != 0 and "FIFO" in r.stderr, r.stderr)
    new_clip = os.path.join(fifo_lib, "bvh", "zz_new.bvh")
    shutil.copy(clip("bvh/07_03.bvh"), new_clip)
    os.mkfifo(new_clip + ".keypose.json")
    r = run("index", fifo_lib, fifos=[swapped, new_clip + ".keypose.json"])
    check("index with a FIFO clip and a FIFO sidecar finishes", not r.hung and r.returncode == 0,
          r.stdout + r.stderr)
    check("index reports the FIFO clip as not a regular file",
          "skipped: bvh/05_20.bvh: not a regular file (a FIFO)" in r.stdout, r.stdout)
    check("index reports the FIFO sidecar", re.search(r"failed: .*zz_new\.bvh\.keypose\.json.*FIFO",
                                                       r.stdout) is not None, r.stdout)
    check("the clip beside the FIFO sidecar is analysed", listed(fifo_lib)["bvh/zz_new.bvh"]["analysed"])


# ---- 3. SIGTERM during index: a clean stop, integrity ok, the next run finishes ----
def section_3():
    big = os.path.join(tmp, "big")
    for part in ("a", "b", "c"):
        shutil.copytree(MOCAP, os.path.join(big, part))
    total = sum(f.lower().endswith((".bvh", ".amc")) for _, _, fs in os.walk(big) for f in fs)
    p = subprocess.Popen([CLI, "index", big, "--jobs", "1", "--no-nice"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    db = os.path.join(big, ".keypose", "library.db")
    cache = os.path.join(big, ".keypose", "cache.db")
    deadline = time.time() + HANG
    # Wait for the first committed results, then stop it.
    while time.time() < deadline and p.poll() is None:
        if os.path.exists(cache):
            try:
                c = sqlite3.connect(cache, timeout=30)
                n = c.execute("SELECT count(*) FROM results").fetchone()[0]
                c.close()
                if n > 0:
                    break
            except sqlite3.Error:
                pass
        time.sleep(0.05)
    check("index still running when signalled", p.poll() is None)
    p.send_signal(signal.SIGTERM)
    try:
        out, err = p.communicate(timeout=HANG)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        check("SIGTERM stops index in bounded time", False)
    check("SIGTERM: exit 143", p.returncode == 143, "%s %s %s" % (p.returncode, out, err))
    check("SIGTERM: says it was cancelled", "cancelled" in out, out)
    check("SIGTERM: library.db integrity ok", integrity(db) == "ok")
    check("SIGTERM: cache.db integrity ok", integrity(cache) == "ok")
    s1 = summary(out)
    r = run("index", big, "--jobs", "2")
    s2 = summary(r.stdout)
    check("after SIGTERM the next index finishes the rest", r.returncode == 0
          and s1["analysed"] + s2["analysed"] == total and s2["analysed"] > 0, r.stdout)
    check("every clip analysed in the end", all(c["analysed"] for c in listed(big).values()))
    # edit --script: SIGTERM between lines exits 143; every acknowledged line is stored.
    target = next(c for c in listed(big).values() if c["path"].endswith("07_01.bvh"))
    frames = [f for f in range(1, 300) if f not in target["keyposes"]][:3]
    p = subprocess.Popen([CLI, "edit", big, "--script", "-"], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    p.stdin.write("%s +%d\n" % (target["path"], frames[0]))
    p.stdin.flush()
    line = p.stdout.readline()
    check("edit --script acknowledges the first line", line.startswith("ok 1"), line)
    p.send_signal(signal.SIGTERM)
    try:
        p.communicate(timeout=HANG)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
    check("SIGTERM stops edit --script with exit 143", p.returncode == 143, str(p.returncode))
    check("the acknowledged edit is stored",
          frames[0] in listed(big)[target["path"]]["edits"]["added"])
    check("library.db integrity ok after the stopped edit", integrity(db) == "ok")
    shutil.rmtree(big)


# ---- 4. A failure is retried when the file's readability changed, and on --retry ----
def section_4():
    if root:
        retry = make_library(os.path.join(tmp, "retry"),
                             ["asf-amc/07.asf", "asf-amc/07_02.amc", "asf-amc/07_05.amc", "bvh/07_01.bvh"])
        for d, dirs, files in os.walk(retry):
            for x in dirs + files:
                os.chown(os.path.join(d, x), NOBODY, NOBODY)
        os.chown(retry, NOBODY, NOBODY)
        asf = os.path.join(retry, "asf-amc", "07.asf")
        os.chmod(asf, 0)
        r = run("index", retry, prefix=as_user(NOBODY))
        s = summary(r.stdout)
        check("unreadable .asf (as nobody): its two clips failed", r.returncode == 0 and s["failed"] == 2,
              r.stdout + r.stderr)
        os.chmod(asf, 0o644)
        r = run("index", retry, prefix=as_user(NOBODY))
        s = summary(r.stdout)
        check("readable again: the next index analyses them", s["analysed"] == 2 and s["failed"] == 0,
              r.stdout)
        with open(os.path.join(retry, "bvh", "zz_cut.bvh"), "wb") as fh, open(clip("bvh/07_01.bvh"), "rb") as src:
            fh.write(src.read(900))
        os.chown(os.path.join(retry, "bvh", "zz_cut.bvh"), NOBODY, NOBODY)
        r = run("index", retry, prefix=as_user(NOBODY))
        check("a bad file fails once", summary(r.stdout)["failed"] == 1, r.stdout)
        s = summary(run("index", retry, prefix=as_user(NOBODY)).stdout)
        check("an unchanged failure is not analysed again", s["failed"] == 1 and s["analysed"] == 0, str(s))
        r = run("index", retry, "--retry", prefix=as_user(NOBODY))
        s = summary(r.stdout)
        check("index --retry analyses it again", r.returncode == 0 and s["analysed"] == 1
              and s["failed"] == 1, r.stdout + r.stderr)
    else:
        print("skip: the permission case needs root to switch to an unprivileged user")


# ---- 5. Identical files renamed in one pass: edits never move to the other file ----
def section_5():
    twins = make_library(os.path.join(tmp, "twins"), ["bvh/07_01.bvh"])
    for n in ("a.bvh", "b.bvh", "e.bvh"):
        shutil.copy(clip("bvh/07_02.bvh" if n == "e.bvh" else "bvh/07_03.bvh"), os.path.join(twins, n))
    run("index", twins)
    auto = listed(twins)["a.bvh"]["keyposes"]
    fa, fb = [f for f in range(3, 200) if f not in auto][:2]
    run("edit", twins, "a.bvh", "--add", str(fa))
    run("edit", twins, "b.bvh", "--add", str(fb))
    run("edit", twins, "e.bvh", "--add", "4")
    os.rename(os.path.join(twins, "a.bvh"), os.path.join(twins, "d.bvh"))
    os.rename(os.path.join(twins, "b.bvh"), os.path.join(twins, "c.bvh"))
    os.rename(os.path.join(twins, "e.bvh"), os.path.join(twins, "f.bvh"))
    r = run("index", twins)
    s = summary(r.stdout)
    clips = listed(twins)
    check("identical twins renamed together: new clips, not moves",
          s["new"] == 2 and s["moved"] == 1 and s["missing"] == 2, r.stdout)
    check("the new paths carry no one's edits", not clips["c.bvh"]["edited"] and not clips["d.bvh"]["edited"],
          str((clips["c.bvh"]["edits"], clips["d.bvh"]["edits"])))
    check("the gone twins keep their own edits, missing",
          clips["a.bvh"]["missing"] and clips["a.bvh"]["edits"]["added"] == [fa]
          and clips["b.bvh"]["missing"] and clips["b.bvh"]["edits"]["added"] == [fb])
    check("a unique file renamed is still a move with its edits", clips["f.bvh"]["edits"]["added"] == [4]
          and "e.bvh" not in clips)


# ---- 6. Symlinks to outside the library: skipped unless --follow-links ----
def section_6():
    links = make_library(os.path.join(tmp, "links"), ["bvh/07_01.bvh"])
    outside = os.path.join(tmp, "outside")
    os.makedirs(outside)
    secret = "SECRET" + "".join(chr(ord("a") + i % 26) for i in range(34)) + "TAIL-NEVER-SHOWN-" * 4
    with open(os.path.join(outside, "shadow"), "w") as fh:
        fh.write(secret + "\n")
    shutil.copy(clip("bvh/07_02.bvh"), os.path.join(outside, "real.bvh"))
    os.symlink(os.path.join(outside, "shadow"), os.path.join(links, "leak.bvh"))
    os.symlink(os.path.join(outside, "real.bvh"), os.path.join(links, "out.bvh"))
    os.symlink(os.path.join(links, "bvh", "07_01.bvh"), os.path.join(links, "inner.bvh"))
    r = run("index", links)
    check("index with links exits 0", r.returncode == 0, r.stdout + r.stderr)
    check("a link to outside is skipped and listed as such",
          "skipped: leak.bvh: link to outside the library" in r.stdout
          and "skipped: out.bvh: link to outside the library" in r.stdout, r.stdout)
    clips = listed(links)
    check("links to outside are not in the library", "leak.bvh" not in clips and "out.bvh" not in clips,
          str(list(clips)))
    check("a link inside the library to a clip inside it is indexed", clips.get("inner.bvh", {}).get("analysed"))
    blob = b"".join(open(os.path.join(links, ".keypose", f), "rb").read()
                    for f in os.listdir(os.path.join(links, ".keypose")))
    check("the outside file's text is nowhere in the databases", b"SECRET" not in blob)
    check("nor in list", "SECRET" not in run("list", links).stdout)
    r = run("index", links, "--follow-links")
    clips = listed(links)
    check("--follow-links indexes the outside clip", r.returncode == 0 and clips["out.bvh"]["analysed"],
          r.stdout)
    problem = clips["leak.bvh"]["problem"]
    check("the outside non-clip fails with a short excerpt only",
          "SECRET" in problem and "TAIL" not in problem and len(problem) < 300, problem)
    r = run("index", links, "--no-follow-links")
    check("--no-follow-links skips them again", "skipped: out.bvh" in r.stdout
          and listed(links)["out.bvh"]["missing"], r.stdout)


# ---- 7. Planted symlinks in .keypose: refused, the target untouched ----
def section_7():
    for what in (".keypose", "library.db", "cache.db", "open.lock"):
        lib = make_library(os.path.join(tmp, "planted-" + what.strip(".")), ["bvh/07_01.bvh"])
        target = os.path.join(tmp, "target-" + what.strip("."))
        if what == ".keypose":
            os.makedirs(target)
            os.symlink(target, os.path.join(lib, ".keypose"))
        else:
            os.makedirs(os.path.join(lib, ".keypose"))
            os.symlink(target, os.path.join(lib, ".keypose", what))
        r = run("index", lib)
        check("planted %s link: index refuses (exit 2) and says why" % what,
              r.returncode == 2 and "symlink" in r.stderr, r.stdout + r.stderr)
        check("planted %s link: the target untouched" % what,
              os.listdir(target) == [] if what == ".keypose" else not os.path.lexists(target))


# ---- 8. The per-user folder with no HOME/XDG: another user's is refused ----
def section_8():
    if root:
        tmpdir = os.path.join(tmp, "tmpdir")
        os.makedirs(tmpdir)
        os.chmod(tmpdir, 0o1777)
        ro = make_library(os.path.join(tmp, "ro"), ["bvh/07_01.bvh"])
        for d, dirs, files in os.walk(ro):
            os.chmod(d, 0o555)
        env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "TMPDIR": tmpdir}
        planted = os.path.join(tmpdir, "keypose-%d" % NOBODY)
        r = subprocess.run([*as_user(NOBODY - 1), "sh", "-c", "mkdir \"$0\" && chmod 0777 \"$0\"",
                            planted], capture_output=True)
        check("the other user made the victim's folder first", r.returncode == 0, r.stderr)
        r = run("index", ro, env=env, prefix=as_user(NOBODY))
        check("a per-user folder made by another user is refused (exit 2, says why)",
              r.returncode == 2 and "refusing the per-user folder" in r.stderr, r.stdout + r.stderr)
        check("nothing written in the other user's folder", os.listdir(planted) == [])
        r = run("index", ro, env=env, prefix=as_user(NOBODY - 2))
        mine = os.path.join(tmpdir, "keypose-%d" % (NOBODY - 2))
        st = os.lstat(mine) if os.path.lexists(mine) else None
        check("with no folder yet: made 0700, owned by the user, index exits 0",
              r.returncode == 0 and st is not None and stat.S_IMODE(st.st_mode) == 0o700
              and st.st_uid == NOBODY - 2, r.stdout + r.stderr)
    else:
        print("skip: the two-user case needs root")


# ---- 9. A crafted rel_path in library.db: nothing written or read outside its root ----
def section_9():
    crafted = make_library(os.path.join(tmp, "crafted"), ["bvh/07_01.bvh", "bvh/02_01.bvh"])
    run("index", crafted)
    os.makedirs(os.path.join(tmp, "x"))
    shutil.copy(clip("bvh/02_01.bvh"), os.path.join(tmp, "x", "02_01.bvh"))
    c = sqlite3.connect(os.path.join(crafted, ".keypose", "library.db"))
    c.execute("UPDATE clips SET rel_path = '../x/02_01.bvh' WHERE rel_path = 'bvh/02_01.bvh'")
    c.commit()
    c.close()
    r = run("edit", crafted, "../x/02_01.bvh", "--export", "-")
    check("edit --export of a crafted path: refused", r.returncode == 2 and "outside" in r.stderr, r.stderr)
    check("edit --export wrote nothing outside the library",
          not os.path.exists(os.path.join(tmp, "x", "02_01.bvh.keypose.json")))
    # A link planted where the export's temp file used to be (<sidecar>.tmp) is never written
    # through: the temp file is made with O_EXCL under an unpredictable name.
    target = os.path.join(tmp, "x", "planted-target")
    side = os.path.join(crafted, "bvh", "07_01.bvh.keypose.json")
    os.symlink(target, side + ".tmp")
    r = run("edit", crafted, "bvh/07_01.bvh", "--add", "7", "--export", "-")
    check("edit --export beside a planted .tmp link exits 0", r.returncode == 0, r.stderr)
    check("the link's target is not written", not os.path.lexists(target))
    with open(side) as fh:
        check("the sidecar holds the edits", json.load(fh)["added"] == [7])
    check("the sidecar is a file of its own, mode 0644",
          not os.path.islink(side) and stat.S_IMODE(os.stat(side).st_mode) == 0o644)
    os.remove(side)
    os.remove(side + ".tmp")
    run("edit", crafted, "bvh/07_01.bvh", "--reset")
    if HAVE_THUMBNAILS:
        out = os.path.join(tmp, "thumbs", "deep")
        r = run("thumbnails", "--library", crafted, "--out", out, "--size", "32x32", prefix=xvfb)
        pngs = [os.path.join(d, f) for d, _, fs in os.walk(tmp) for f in fs if f.endswith(".png")
                and not d.startswith(os.path.join(tmp, "fifo-out"))]
        check("thumbnails --library: no PNG outside --out", all(p.startswith(out + os.sep) for p in pngs),
              str([p for p in pngs if not p.startswith(out + os.sep)][:3]))
        check("thumbnails --library: the crafted clip reported invalid, the other drawn",
              r.returncode == 1 and "../x/02_01.bvh: error: invalid clip" in r.stderr
              and os.path.isdir(os.path.join(out, "bvh", "07_01")), r.stderr)


# ---- 10. Disk full names the file; a no-op edit says so ----
def section_10():
    small = make_library(os.path.join(tmp, "small"), ["bvh/07_01.bvh"])
    check("small library indexed", run("index", small).returncode == 0)
    r = run("list", small, "--json", "/dev/full")
    check("list --json to a full disk: exit 1, names the file and the reason",
          r.returncode == 1 and "/dev/full" in r.stderr and "No space left" in r.stderr, r.stderr)
    walk = listed(small)["bvh/07_01.bvh"]
    r = run("similar", small, "bvh/07_01.bvh:%d" % walk["keyposes"][0], "--json", "/dev/full")
    check("similar --json to a full disk: names the file",
          r.returncode == 1 and "/dev/full" in r.stderr and "No space left" in r.stderr, r.stderr)
    f = walk["keyposes"][1]
    r = run("edit", small, "bvh/07_01.bvh", "--add", str(f))
    check("edit --add of an automatic keypose says nothing is stored",
          r.returncode == 0 and "frame %d is already a keypose; nothing stored" % f in r.stdout, r.stdout)
    g = next(x for x in range(1, 300) if x not in walk["keyposes"])
    r = run("edit", small, "bvh/07_01.bvh", "--remove", str(g))
    check("edit --remove of a non-keypose says nothing is stored",
          r.returncode == 0 and "frame %d is not a keypose; nothing stored" % g in r.stdout, r.stdout)
    check("no edit stored by either", not listed(small)["bvh/07_01.bvh"]["edited"])



try:
    for section in (section_1, section_2, section_3, section_4, section_5, section_6, section_7,
                    section_8, section_9, section_10):
        run_section(section)
finally:
    shutil.rmtree(tmp, ignore_errors=True)

if _failed:
    print("%d failed: %s" % (len(_failed), ", ".join(_failed)))
    sys.exit(1)
finish()
