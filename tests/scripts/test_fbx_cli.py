#!/usr/bin/env python3
"""FBX end to end (issue 16): `keypose-cli analyze X.fbx` reads the shared animated files
(../shared/formats/fbx) with the frame counts, rates and bones SOURCES.md states (binary 7400 and
7700, ASCII 6100), a take is chosen with `file.fbx#take`; `index` picks .fbx files up with format
"fbx" and the same keyposes as analyze; a truncated copy (made here, in a temporary folder) is
refused with the byte offset, and listed as a failure by index.

    test_fbx_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure."""
import json
import os
import re
import shutil
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from cli_check import check, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(HERE, "..", "..", "..", "shared", "mocap")
FBX = os.path.join(MOCAP, "..", "formats", "fbx")
configure(CLI, MOCAP)

# From ../shared/formats/SOURCES.md: frames, rate, take.
SAMPLES = {
    "assimp_huesitos.fbx": (40, 25.0, "Armature|Action"),
    "ufbx_max_transformed_skin_6100_ascii.fbx": (101, 30.0, "Take 001"),
    "ufbx_maya_kenney_character_7700_binary.fbx": (21, 24.0, "Take 001"),
}
for f in SAMPLES:
    if not os.path.exists(os.path.join(FBX, f)):
        print("missing", os.path.join(FBX, f))
        sys.exit(1)  # never a skip: the data is part of the test

tmp = tempfile.mkdtemp(prefix="keypose-fbx-cli-")
try:
    lib = os.path.join(tmp, "lib")
    os.mkdir(lib)
    analysed = {}
    for f, (frames, fps, take) in SAMPLES.items():
        shutil.copyfile(os.path.join(FBX, f), os.path.join(lib, f))
        out = os.path.join(tmp, f + ".json")
        r = run("analyze", os.path.join(lib, f), "--json", out)
        check(f + ": analyze exits 0", r.returncode == 0, r.stderr)
        doc = json.load(open(out))
        check(f + ": frames and rate as SOURCES.md states",
              doc["frames"] == frames and abs(doc["fps"] - fps) < 1e-9, str((doc["frames"], doc["fps"])))
        analysed[f] = doc
        # The take named after '#': the same clip.
        out2 = os.path.join(tmp, f + ".take.json")
        r = run("analyze", os.path.join(lib, f) + "#" + take, "--json", out2)
        check(f + "#" + take + ": analyze exits 0", r.returncode == 0, r.stderr)
        doc2 = json.load(open(out2))
        check(f + "#" + take + ": same keyposes as the default take",
              [k["frame"] for k in doc2["keyposes"]] == [k["frame"] for k in doc["keyposes"]])
    r = run("analyze", os.path.join(lib, "assimp_huesitos.fbx") + "#no such take")
    check("unknown take: exit 1 naming the takes there",
          r.returncode != 0 and "'Armature|Action'" in r.stderr, r.stderr)

    # A broken copy: cut in the middle of a record.
    data = open(os.path.join(FBX, "assimp_huesitos.fbx"), "rb").read()
    bad = os.path.join(lib, "zz_bad.fbx")
    open(bad, "wb").write(data[: len(data) // 2])
    r = run("analyze", bad)
    check("truncated: exit 1 with the byte offset",
          r.returncode != 0 and re.search(r"zz_bad\.fbx: error: byte \d+: ", r.stderr) is not None,
          r.stderr)

    # The library picks .fbx files up, format "fbx", same keyposes as analyze.
    r = run("index", lib, "--jobs", "1")
    check("index exits 0", r.returncode == 0, r.stderr)
    check("index reports the broken file", "zz_bad.fbx" in r.stdout and "byte" in r.stdout, r.stdout)
    r = run("list", lib, "--json", "-")
    check("list exits 0", r.returncode == 0, r.stderr)
    clips = {c["path"]: c for c in json.loads(r.stdout)["clips"]}
    for f, doc in analysed.items():
        check(f + " listed", f in clips, str(sorted(clips)))
        check(f + ": format fbx", clips[f].get("format") == "fbx", str(clips[f].get("format")))
        check(f + ": list keyposes = analyze keyposes",
              clips[f]["keyposes"] == [k["frame"] for k in doc["keyposes"]],
              str((clips[f]["keyposes"], doc["keyposes"])))
finally:
    shutil.rmtree(tmp, ignore_errors=True)
finish()
