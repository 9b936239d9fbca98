#!/usr/bin/env python3
"""The team library end to end (issue 20): keypose-cli server init, index --server, edit
--server, list --server on temporary copies of shared clips, against the test server of the
CTest fixture "pg" ($KEYPOSE_PG_URL, postgresql://USER@/postgres?host=DIR). Checked against
the server's tables read with psql (an independent view) and against the same clips indexed
with SQLite.

    test_library_server_cli.py PATH/TO/keypose-cli"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
from cli_check import check, clip, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)
ADMIN = os.environ.get("KEYPOSE_PG_URL", "")
if not ADMIN:
    print("no PostgreSQL test server: KEYPOSE_PG_URL unset (CTest fixture 'pg')")
    sys.exit(1)  # never a skip
CLIPS = ["bvh/07_01.bvh", "bvh/05_20.bvh", "bvh/02_01.bvh"]


def psql(url, sql):
    r = subprocess.run(["psql", "-X", "-A", "-t", "-v", "ON_ERROR_STOP=1", url, "-c", sql],
                       capture_output=True, text=True, timeout=60)
    check("psql " + sql[:40], r.returncode == 0, r.stderr)
    return r.stdout.strip()


def copy_clips(dest):
    for rel in CLIPS:
        os.makedirs(os.path.join(dest, os.path.dirname(rel)), exist_ok=True)
        shutil.copyfile(clip(rel), os.path.join(dest, rel))


def listed(lib, *extra):
    r = run("list", lib, "--json", "-", *extra)
    check("list --json exits 0", r.returncode == 0, r.stderr)
    return {c["path"]: c for c in json.loads(r.stdout)["clips"]}


name = "kp_cli_%d" % os.getpid()
psql(ADMIN, "CREATE DATABASE " + name)
url = ADMIN.replace("/postgres?", "/%s?" % name)
tmp = tempfile.mkdtemp(prefix="keypose-server-cli-")
try:
    lib = os.path.join(tmp, "here", "lib")
    other = os.path.join(tmp, "mounted", "elsewhere")  # the same share on another machine
    alone = os.path.join(tmp, "sqlite")
    for d in (lib, other, alone):
        copy_clips(d)

    r = run("list", lib, "--server", url)
    check("no schema yet: exit 2", r.returncode == 2, r.stdout + r.stderr)
    check("no schema yet: says server init", "server init" in r.stderr, r.stderr)
    r = run("server", "init", url)
    check("server init exits 0", r.returncode == 0, r.stderr)
    check("server init says it created the schema", "created the schema" in r.stdout, r.stdout)
    r = run("server", "init", url)
    check("server init again: up to date", "up to date" in r.stdout, r.stdout)

    r = run("index", lib, "--server", url, "--jobs", "2", "--no-progress")
    check("index --server exits 0", r.returncode == 0, r.stderr)
    check("the clips are on the server",
          psql(url, "SELECT string_agg(rel_path, ',' ORDER BY rel_path) FROM keypose.clips")
          == ",".join(sorted(CLIPS)))
    r = run("index", alone, "--jobs", "2", "--no-progress")
    check("index (SQLite) exits 0", r.returncode == 0, r.stderr)
    served, local = listed(lib, "--server", url), listed(alone)
    for rel in CLIPS:
        check("%s: the same automatic keyposes on both backends" % rel,
              served[rel]["keyposes"] == local[rel]["keyposes"] and served[rel]["keyposes"],
              "%s vs %s" % (served[rel]["keyposes"], local[rel]["keyposes"]))

    frame = 3
    before = served[CLIPS[0]]["keyposes"]
    while frame in before:
        frame += 1
    r = run("edit", lib, CLIPS[0], "--add", str(frame), "--server", url)
    check("edit --server exits 0", r.returncode == 0, r.stderr)
    row = psql(url, "SELECT e.frame, e.keypose, e.changed_by = current_user FROM keypose.edits e "
                    "JOIN keypose.clips c ON c.id = e.clip_id WHERE c.rel_path = '%s'" % CLIPS[0])
    check("one edit row on the server, by this role", row == "%d|t|t" % frame, row)
    check("the SQLite library is untouched", frame not in listed(alone)[CLIPS[0]]["keyposes"])

    # Another machine: the share at another path, its own cache; sees the edit.
    r = run("index", other, "--server", url, "--jobs", "2", "--no-progress",
            "--db", os.path.join(tmp, "other-db"))
    check("index from another root exits 0", r.returncode == 0, r.stderr)
    seen = listed(other, "--server", url, "--db", os.path.join(tmp, "other-db"))
    check("the other machine sees the edit", frame in seen[CLIPS[0]]["keyposes"],
          str(seen[CLIPS[0]]["keyposes"]))
    check("still one row per clip", psql(url, "SELECT count(*) FROM keypose.clips") == "3")

    # An unreachable server: a clear error naming it, never the password.
    bad = "host=%s/nowhere dbname=x user=y password=Secr3t-pw" % tmp
    r = run("list", lib, "--server", bad)
    check("unreachable: exit 2", r.returncode == 2, r.stderr)
    check("unreachable: names the server", "nowhere" in r.stderr and "cannot connect" in r.stderr,
          r.stderr)
    check("unreachable: no password", "Secr3t" not in r.stderr + r.stdout, r.stderr)
finally:
    shutil.rmtree(tmp, ignore_errors=True)
    subprocess.run(["psql", "-X", ADMIN, "-c", "DROP DATABASE IF EXISTS %s WITH (FORCE)" % name],
                   capture_output=True)
finish()
