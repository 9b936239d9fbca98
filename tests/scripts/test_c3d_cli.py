#!/usr/bin/env python3
"""C3D end to end (issue 16): `keypose-cli analyze X.c3d` reads the shared samples
(../shared/formats/c3d) with the frame counts and rates SOURCES.md states, analyses the
Plug-in Gait clip with the 16 known points and the others generically; `index` picks .c3d files
up with format "c3d" and the same keyposes as analyze; a broken copy (made here, in a temporary
folder) is refused with the byte offset, and listed as a failure by index.

    test_c3d_cli.py PATH/TO/keypose-cli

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
C3D = os.path.join(MOCAP, "..", "formats", "c3d")
configure(CLI, MOCAP)

# From ../shared/formats/SOURCES.md: frames, rate.
SAMPLES = {
    "c3dorg_sample00_NexGen_test1.c3d": (721, 128.0),
    "c3dorg_sample01_Eb015vr.c3d": (450, 50.0),
    "c3dorg_sample03_gait-pig.c3d": (142, 50.0),
}
for f in SAMPLES:
    if not os.path.exists(os.path.join(C3D, f)):
        print("missing", os.path.join(C3D, f))
        sys.exit(1)  # never a skip: the data is part of the test

tmp = tempfile.mkdtemp(prefix="keypose-c3d-cli-")
try:
    lib = os.path.join(tmp, "lib")
    os.mkdir(lib)
    analysed = {}
    for f, (frames, fps) in SAMPLES.items():
        shutil.copyfile(os.path.join(C3D, f), os.path.join(lib, f))
        out = os.path.join(tmp, f + ".json")
        r = run("analyze", os.path.join(lib, f), "--json", out)
        check(f + ": analyze exits 0", r.returncode == 0, r.stderr)
        doc = json.load(open(out))
        check(f + ": frames and rate as SOURCES.md states",
              doc["frames"] == frames and abs(doc["fps"] - fps) < 1e-9, str((doc["frames"], doc["fps"])))
        check(f + ": keyposes found", len(doc["keyposes"]) >= 1)
        analysed[f] = doc
    nex = analysed["c3dorg_sample00_NexGen_test1.c3d"]
    check("NexGen: Plug-in Gait, not generic",
          not nex["generic"] and nex["joint_scheme"] == "plug-in-gait markers", nex["joint_scheme"])
    check("NexGen: shoulder = LSHO, knee = RKNE",
          nex["joints"]["LShoulder"] == "LSHO" and nex["joints"]["RKnee"] == "RKNE", str(nex["joints"]))
    check("gait-pig (lower body only): generic", analysed["c3dorg_sample03_gait-pig.c3d"]["generic"])

    # A broken copy: the parameter block pointer beyond the end of the file.
    data = bytearray(open(os.path.join(C3D, "c3dorg_sample01_Eb015vr.c3d"), "rb").read())
    data[0] = 250
    bad = os.path.join(lib, "zz_bad.c3d")
    open(bad, "wb").write(bytes(data))
    r = run("analyze", bad)
    check("broken: exit 1 with the byte offset",
          r.returncode != 0 and re.search(r"zz_bad\.c3d: error: byte \d+: expected a parameter block",
                                          r.stderr) is not None, r.stderr)

    # The library picks .c3d files up, format "c3d", same keyposes as analyze.
    r = run("index", lib, "--jobs", "1")
    check("index exits 0", r.returncode == 0, r.stderr)
    check("index reports the broken file", "zz_bad.c3d" in r.stdout and "byte" in r.stdout, r.stdout)
    r = run("list", lib, "--json", "-")
    check("list exits 0", r.returncode == 0, r.stderr)
    clips = {c["path"]: c for c in json.loads(r.stdout)["clips"]}
    for f, doc in analysed.items():
        check(f + " listed", f in clips, str(sorted(clips)))
        check(f + ": format c3d", clips[f].get("format") == "c3d", str(clips[f].get("format")))
        check(f + ": list keyposes = analyze keyposes",
              clips[f]["keyposes"] == [k["frame"] for k in doc["keyposes"]],
              str((clips[f]["keyposes"], doc["keyposes"])))
finally:
    shutil.rmtree(tmp, ignore_errors=True)
finish()
