#!/usr/bin/env python3
"""End-to-end tests of keypose-cli on the shared clips and on broken variants derived at test time.

    test_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure; prints 'N passed, 0 failed' at the end."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
from cli_check import check, clip, configure, finish, run  # noqa: E402

CLI = sys.argv[1]
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)


tmp = tempfile.mkdtemp(prefix="keypose-cli-test-")
try:
    walk = clip("bvh/07_01.bvh")

    # One clip: one JSON object with the documented fields.
    r = run("analyze", walk, "--json", "-")
    check("single clip exits 0", r.returncode == 0, r.stderr)
    doc = json.loads(r.stdout)
    check("single clip gives an object", isinstance(doc, dict))
    for key in ("clip", "fps", "frames", "frame_convention", "keyposes", "candidates", "clusters",
                "mojena_threshold", "warnings", "timings_ms"):
        check("field " + key, key in doc)
    check("keypose fields", all(set(k) >= {"frame", "time", "intensity", "rank"} for k in doc["keyposes"]))
    check("chain fields", all(set(l) >= {"scale_hz", "frame", "u"} for c in doc["candidates"] for l in c["chain"]))
    check("lead-in reported", any(w["code"] == "leadin-excluded" for w in doc["warnings"]))

    # Several clips, in parallel: an array in input order; one broken clip fails alone.
    broken = os.path.join(tmp, "truncated.bvh")
    with open(walk, "rb") as fh:
        data = fh.read()
    cut = data.index(b"MOTION")
    with open(broken, "wb") as fh:
        fh.write(data[: cut // 2])  # hierarchy cut in the middle
    amc = clip("asf-amc/07_02.amc")
    r = run("analyze", walk, broken, amc, "--jobs", "2", "--json", os.path.join(tmp, "all.json"),
            "--csv", os.path.join(tmp, "kp.csv"))
    check("a failing clip makes the exit code non-zero", r.returncode != 0)
    check("the error names the file and line", "truncated.bvh:" in r.stderr and "error:" in r.stderr, r.stderr)
    with open(os.path.join(tmp, "all.json")) as fh:
        arr = json.load(fh)
    check("array in input order", [a.get("clip") for a in arr][0] == "07_01.bvh" and arr[2]["clip"] == "07_02.amc",
          str([a.get("clip") for a in arr]))
    check("failed clip in its place", "error" in arr[1])
    check("amc found its asf (07.asf beside it)", arr[2]["joint_scheme"] == "cmu-asf")
    for a in (arr[0], arr[2]):
        check("%s: a source for every role" % a["clip"],
              set(a["joint_sources"]) == set(a["joints"]) and len(a["joints"]) == 16, str(a.get("joint_sources")))
        # CMU-Daz has no toe joint: the foot's End Site stands in (docs/method.md).
        check("%s: CMU joints found by name, toes may stand in" % a["clip"],
              all(v == "name" or (v == "stand-in" and r.endswith("Toe"))
                  for r, v in a["joint_sources"].items())
              and sum(v == "name" for v in a["joint_sources"].values()) >= 14, str(a["joint_sources"]))
        check("%s: Y up, detected" % a["clip"],
              a["up_axis"] == {"axis": "Y", "sign": 1, "detected": True} and a["generic"] is False,
              str(a["up_axis"]))
    with open(os.path.join(tmp, "kp.csv")) as fh:
        rows = fh.read().strip().splitlines()
    check("csv header", rows[0] == "clip,frame,time,intensity,rank")
    check("csv rows for both good clips", len(rows) - 1 == len(arr[0]["keyposes"]) + len(arr[2]["keyposes"]))

    # A file accepted with repairs says so: fewer rows than Frames: declares.
    short = os.path.join(tmp, "short.bvh")
    lines = data.decode().splitlines()
    with open(short, "w") as fh:
        fh.write("\n".join(lines[:-40]) + "\n")
    r = run("analyze", short, "--json", "-")
    check("short file still analyses", r.returncode == 0, r.stderr)
    check("short file warns", any("frames" in w["code"] for w in json.loads(r.stdout)["warnings"]),
          r.stdout[:300])

    # --asf, and an .amc whose skeleton cannot be found.
    lone = os.path.join(tmp, "lone")
    os.mkdir(lone)
    shutil.copy(amc, os.path.join(lone, "07_02.amc"))
    r = run("analyze", os.path.join(lone, "07_02.amc"))
    check("amc without asf fails clearly", r.returncode != 0 and ".asf" in r.stderr, r.stderr)
    r = run("analyze", os.path.join(lone, "07_02.amc"), "--asf", clip("asf-amc/07.asf"), "--json", "-")
    check("--asf is used", r.returncode == 0 and json.loads(r.stdout)["frames"] == 329, r.stderr)

    # Parameters.
    r = run("analyze", walk, "--param", "fmin=1", "--json", "-")
    check("--param changes the bank", json.loads(r.stdout)["n_scales"] < 72)
    r = run("analyze", walk, "--param", "bogus=1")
    check("unknown parameter is an error", r.returncode != 0 and "bogus" in r.stderr, r.stderr)
    r = run("analyze", walk, "--param", "leadin=off", "--json", "-")
    check("leadin=off keeps frame 0", json.loads(r.stdout)["first_frame"] == 0)

    # An unknown joint name: the structure still finds the knee; a mapping file can set it.
    renamed = os.path.join(tmp, "renamed.bvh")
    with open(renamed, "w") as fh:
        fh.write(data.decode().replace("lShin", "lLowerThing"))
    r = run("analyze", renamed, "--json", "-")
    check("a renamed knee is found by the structure",
          r.returncode == 0 and json.loads(r.stdout)["joints"]["LKnee"] == "lLowerThing", r.stderr)
    mapping = os.path.join(tmp, "roles.map")
    with open(mapping, "w") as fh:
        fh.write("# my rig\nLKnee = lThigh\n")
    r = run("analyze", renamed, "--map", mapping, "--json", "-")
    check("a mapping file sets the role",
          r.returncode == 0 and json.loads(r.stdout)["joints"]["LKnee"] == "lThigh", r.stderr)
    # --mapping-store: a mapping given once is remembered for the skeleton and applied to a
    # second clip of it given none.
    store = os.path.join(tmp, "store")
    r = run("analyze", renamed, "--map", mapping, "--mapping-store", store, "--json", "-")
    check("--mapping-store remembers", r.returncode == 0 and os.path.exists(os.path.join(store, "role_mappings.json")), r.stderr)
    second = os.path.join(tmp, "second.bvh")
    shutil.copy(renamed, second)
    r = run("analyze", second, "--mapping-store", store, "--json", "-")
    check("--mapping-store applies the remembered mapping",
          r.returncode == 0 and json.loads(r.stdout)["joints"]["LKnee"] == "lThigh", r.stderr)
    r = run("analyze", clip("bvh/05_20.bvh"), "--map", mapping, "--mapping-store", store)
    check("a mapping that does not fit is not remembered",
          r.returncode != 0 and json.load(open(os.path.join(store, "role_mappings.json")))["mappings"].__len__() == 1,
          r.stderr)
    r = run("analyze", renamed, "--param", "map.LKnee=NoSuchJoint")
    check("a mapping naming no joint is an error",
          r.returncode != 0 and "NoSuchJoint" in r.stderr, r.stderr)

    # Garbage does not crash.
    garbage = os.path.join(tmp, "garbage.bvh")
    with open(garbage, "wb") as fh:
        fh.write(bytes(range(256)) * 64)
    r = run("analyze", garbage)
    check("binary garbage is an error, not a crash", r.returncode == 1 and "error" in r.stderr, r.stderr)

    # glTF (../shared/formats/gltf beside the mocap folder; counts from its SOURCES.md): the first
    # animation by default, another by "#name" or "#index", an unknown one is an error.
    cesium = clip("../formats/gltf/CesiumMan.glb")
    r = run("analyze", cesium, "--json", "-")
    check("a .glb is analysed", r.returncode == 0, r.stderr)
    doc = json.loads(r.stdout) if r.returncode == 0 else {}
    check("CesiumMan.glb: 49 frames at 24 fps",
          doc.get("frames") == 49 and abs(doc.get("fps", 0) - 24) < 1e-6, r.stdout[:300])
    fox = clip("../formats/gltf/Fox.glb")
    r = run("analyze", fox + "#Walk", "--json", "-")
    check("Fox.glb#Walk: 18 frames", r.returncode == 0 and json.loads(r.stdout)["frames"] == 18,
          r.stderr)
    r = run("analyze", fox + "#2", "--json", "-")
    check("Fox.glb#2 (Run) is analysed", r.returncode == 0, r.stderr)
    r = run("analyze", fox + "#Jump")
    check("an unknown animation is an error", r.returncode == 1 and "Jump" in r.stderr, r.stderr)
finally:
    shutil.rmtree(tmp)

finish()
