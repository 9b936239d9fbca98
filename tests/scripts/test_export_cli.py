#!/usr/bin/env python3
"""`keypose-cli export` end to end on the shared clips (issue 16; docs/formats.md, "Export").

    test_export_cli.py PATH/TO/keypose-cli [--blender]

Every written file is read back by the Python reference's reader (../shared/reference/bvh.py,
its own FK) and compared with the reference's FK of the original clip (bvh.py / asfamc.py): at
every keypose frame the joint positions agree within 1e-4 body heights; between keyposes the
frames equal an independent slerp (scipy's Slerp on the reference's local rotations); --hold
frames equal the held keypose; --range frames equal the original's. Bad input: bad ranges, the
input as output, an unwritable folder as an unprivileged user (setpriv, uid 65534).

With --blender: every shared walk (and an ASF/AMC walk and a glTF clip) exported with --keyframes
is imported by Blender (headless, tests/scripts/blender_bvh_positions.py) and its armature's joint
positions at the keypose frames compared with the original's, within 1e-4 body heights. Blender
missing is a failure under CI=true. Conversions stay in the test's temp folder.

Exits non-zero on the first failure."""
import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

CLI = sys.argv[1]
BLENDER = "--blender" in sys.argv[2:]
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(ROOT, "..", "shared", "mocap")
REFERENCE = os.environ.get("KEYPOSE_REFERENCE_DIR") or os.path.join(ROOT, "..", "shared", "reference")
sys.path.insert(0, REFERENCE)
import asfamc  # noqa: E402  (the reference's readers)
import bvh as refbvh  # noqa: E402
from cli_check import check, clip, configure, finish, run  # noqa: E402

configure(CLI, MOCAP)
TOL = 1e-4  # body heights

# Every shared walk with ground truth under tests/data/truth: the BVH ones, and the ASF/AMC ones.
BVH_WALKS = ["bvh/02_01.bvh", "bvh/07_01.bvh", "bvh/07_02.bvh", "bvh/07_03.bvh", "bvh/07_06.bvh",
             "bvh/08_01.bvh", "bvh/08_02.bvh", "bvh/12_01.bvh",
             "bvh-other/bandainamco_dataset-1_walk_normal_001.bvh"]
AMC_WALKS = ["asf-amc/06_01.amc", "asf-amc/07_02.amc", "asf-amc/07_05.amc"]
GLTF = "../formats/gltf/CesiumMan.glb"


def link_into(tmp, path):
    """The clip in the temp folder by a symbolic link (its .asf too), so that a sidecar written
    there is this test's alone; the shared file is never written."""
    d = tempfile.mkdtemp(dir=tmp)
    os.chmod(d, 0o755)
    dst = os.path.join(d, os.path.basename(path))
    os.symlink(os.path.abspath(path), dst)
    if path.endswith(".amc"):
        asf = os.path.join(os.path.dirname(path), os.path.basename(path).split("_")[0] + ".asf")
        os.symlink(os.path.abspath(asf), os.path.join(d, os.path.basename(asf)))
    return dst


def analysis(path):
    r = run("analyze", path, "--json", "-")
    check(os.path.basename(path) + ": analyze", r.returncode == 0, r.stderr)
    return json.loads(r.stdout)


def export(path, out, *args):
    r = run("export", path, "--bvh", out, *args)
    check("%s: export %s" % (os.path.basename(path), " ".join(args)), r.returncode == 0, r.stderr)
    return r


def by_name(b, positions):
    """{joint name: (F, 3)} from the reference's (F, J, 3)."""
    return {j.name: positions[:, i] for i, j in enumerate(b.joints)}


def max_error(a, b, names):
    return max(float(np.max(np.linalg.norm(a[n] - b[n], axis=-1))) for n in names)


def local_state(b, frames):
    """The reference's local rotation (F, J) as scipy Rotations and translations (F, J, 3),
    as its forward_kinematics composes them (intrinsic, file order; positions replace OFFSETs)."""
    mot = b.motion[frames]
    F, J = mot.shape[0], len(b.joints)
    rots, trans = [], np.zeros((F, J, 3))
    for ji, jt in enumerate(b.joints):
        trans[:, ji] = jt.offset
        R = Rotation.identity(F)
        for ci, ch in enumerate(jt.channels):
            col = mot[:, jt.chan_index + ci]
            if ch.lower().endswith("position"):
                trans[:, ji, "XYZ".index(ch[0].upper())] = col
            else:
                R = R * Rotation.from_euler(ch[0].upper(), col, degrees=True)
        rots.append(R)
    return rots, trans


def fk_local(b, rots, trans):
    """World positions (J, 3) from one frame's local rotations (scipy) and translations."""
    J = len(b.joints)
    pos, rot = np.zeros((J, 3)), [None] * J
    for ji, jt in enumerate(b.joints):
        R = rots[ji].as_matrix()
        if jt.parent < 0:
            pos[ji], rot[ji] = trans[ji], R
        else:
            pos[ji] = pos[jt.parent] + rot[jt.parent] @ trans[ji]
            rot[ji] = rot[jt.parent] @ R
    return pos


def slerped(b, a, c, f):
    """Frame f between keyposes a < f < c rebuilt independently: per joint scipy's Slerp of the
    local rotations at a and c, translations linear; then the reference's FK."""
    rots, trans = local_state(b, [a, c])
    t = (f - a) / (c - a)
    mid = [Slerp([0.0, 1.0], Rotation.concatenate([r[0], r[1]]))([t])[0] for r in rots]
    return fk_local(b, mid, (1 - t) * trans[0] + t * trans[1])


tmp = tempfile.mkdtemp(prefix="keypose-export-test-")
os.chmod(tmp, 0o755)
try:
    if not BLENDER:
        # ---- BVH and ASF/AMC walks: keyframes, hold, range, through the reference reader ----
        for rel in BVH_WALKS + AMC_WALKS:
            src = link_into(tmp, clip(rel))
            name = os.path.basename(src)
            doc = analysis(src)
            keys = [k["frame"] for k in doc["keyposes"]]
            check(name + ": has keyposes", len(keys) >= 2, keys)
            orig = asfamc.load_clip(src)
            height = refbvh.rest_height(orig)[0]
            out = os.path.join(os.path.dirname(src), "keyframes.bvh")
            export(src, out, "--keyframes")
            back = refbvh.parse_bvh(out)
            check(name + ": the reference reads every frame back",
                  back.n_frames == orig.n_frames, (back.n_frames, orig.n_frames))
            check(name + ": same joints, same names", back.names() == orig.names(),
                  (back.names()[:5], orig.names()[:5]))
            names = orig.names()
            o = by_name(orig, orig.forward_kinematics(frames=keys))
            e = by_name(back, back.forward_kinematics(frames=keys))
            err = max_error(o, e, names) / height
            check("%s: at the %d keyposes the joints are the original's (%.2g body heights)"
                  % (name, len(keys), err), err < TOL)
            # Before the first and after the last keypose: held.
            edge = [f for f in (0, keys[0] - 1, keys[-1] + 1, orig.n_frames - 1)
                    if 0 <= f < keys[0] or keys[-1] < f < orig.n_frames]
            if edge:
                held = back.forward_kinematics(frames=edge)
                want = orig.forward_kinematics(
                    frames=[keys[0] if f < keys[0] else keys[-1] for f in edge])
                err = float(np.max(np.linalg.norm(held - want, axis=-1))) / height
                check("%s: frames %s hold the first / last keypose (%.2g)" % (name, edge, err),
                      err < TOL)
            if rel.endswith(".bvh"):
                # Between keyposes: an independent slerp (scipy) of the original's rotations.
                worst = 0.0
                for a, c in zip(keys, keys[1:]):
                    if c - a < 2:
                        continue
                    for f in sorted({a + 1, (a + c) // 2, c - 1}):
                        want = slerped(orig, a, c, f)
                        got = back.forward_kinematics(frames=[f])[0]
                        worst = max(worst, float(np.max(np.linalg.norm(got - want, axis=-1))))
                check("%s: frames between keyposes are the slerp (%.2g body heights)"
                      % (name, worst / height), worst / height < TOL)

            if rel in ("bvh/07_01.bvh", "asf-amc/07_05.amc"):
                # --hold: every frame is the last keypose at or before it (the first before it).
                out = os.path.join(os.path.dirname(src), "hold.bvh")
                export(src, out, "--keyframes", "--hold")
                back = refbvh.parse_bvh(out)
                frames = list(range(orig.n_frames))
                held = [max([k for k in keys if k <= f], default=keys[0]) for f in frames]
                err = float(np.max(np.linalg.norm(back.forward_kinematics(frames=frames)
                                                  - orig.forward_kinematics(frames=held),
                                                  axis=-1))) / height
                check("%s: --hold holds each keypose until the next (%.2g)" % (name, err),
                      err < TOL)
                # --range: the trimmed clip, frame i = original frame FIRST + i.
                first, last = 17, orig.n_frames - 23
                out = os.path.join(os.path.dirname(src), "range.bvh")
                export(src, out, "--range", "%d:%d" % (first, last))
                back = refbvh.parse_bvh(out)
                check(name + ": --range writes LAST − FIRST + 1 frames",
                      back.n_frames == last - first + 1, back.n_frames)
                err = float(np.max(np.linalg.norm(
                    back.forward_kinematics() - orig.forward_kinematics(
                        frames=list(range(first, last + 1))), axis=-1))) / height
                check("%s: --range frames are the original's (%.2g)" % (name, err), err < TOL)
                check(name + ": frame time kept", abs(back.frame_time - orig.frame_time) < 1e-6,
                      (back.frame_time, orig.frame_time))

        # ---- the user's edits: a sidecar beside the clip is applied ----
        src = link_into(tmp, clip("bvh/07_01.bvh"))
        keys = [k["frame"] for k in analysis(src)["keyposes"]]
        orig = refbvh.parse_bvh(src)
        height = refbvh.rest_height(orig)[0]
        added = (keys[0] + keys[1]) // 2
        removed = keys[2]
        with open(src + ".keypose.json", "w") as fh:
            json.dump({"format": "keypose-edits", "version": 1, "clip": "07_01.bvh",
                       "added": [added], "removed": [removed]}, fh)
        out = os.path.join(os.path.dirname(src), "edited.bvh")
        r = export(src, out, "--keyframes", "--hold")
        check("the sidecar's edits are counted", ("from %d keyposes" % len(keys)) in r.stdout,
              r.stdout)
        back = refbvh.parse_bvh(out)
        got = back.forward_kinematics(frames=[added, removed])
        want = orig.forward_kinematics(frames=[added, keys[1]])
        err = float(np.max(np.linalg.norm(got - want, axis=-1))) / height
        check("an added keypose is held, a removed one is not (%.2g)" % err, err < TOL)

        # ---- an exported clip exports again to the same motion (BVH in, BVH out) ----
        again = os.path.join(tmp, "again.bvh")
        export(out, again)
        b2 = refbvh.parse_bvh(again)
        err = float(np.max(np.abs(b2.motion - back.motion)))
        check("a written BVH re-exports to the same channel values (%.2g)" % err, err < 1e-5)

        # ---- glTF: the reference cannot read glTF; it reads our BVH, checked against Blender
        # below and against our glTF reader in the core tests. Here: it reads, joints kept.
        g = clip(GLTF)
        out = os.path.join(tmp, "cesium.bvh")
        export(g, out, "--keyframes")
        back = refbvh.parse_bvh(out)
        doc = analysis(g)
        check("CesiumMan: every frame and joint", back.n_frames == doc["frames"]
              and len([j for j in back.joints if not j.is_end]) == 19, (back.n_frames,))

        # ---- bad input ----
        src07 = clip("bvh/07_01.bvh")
        for bad, why in (("5:3", "FIRST"), ("0:317", "0:316"), ("-1:10", "FIRST"),
                         ("a:10", "whole number"), ("10", "FIRST:LAST")):
            r = run("export", src07, "--bvh", os.path.join(tmp, "bad.bvh"), "--range", bad)
            check("--range %s: exit 2, says why" % bad,
                  r.returncode == 2 and why in r.stderr and "07_01.bvh" in r.stderr, r.stderr)
        check("a bad range writes nothing", not os.path.exists(os.path.join(tmp, "bad.bvh")))
        copy = os.path.join(tmp, "own.bvh")
        shutil.copyfile(src07, copy)
        before = open(copy, "rb").read()
        r = run("export", copy, "--bvh", copy)
        check("the input as output is refused", r.returncode == 2 and "input" in r.stderr,
              r.stderr)
        r = run("export", copy, "--bvh", os.path.join(tmp, ".", "own.bvh"), "--keyframes")
        check("... also by another spelling of its path", r.returncode == 2, r.stderr)
        check("... and the input is untouched", open(copy, "rb").read() == before)
        r = run("export", src07, "--bvh", os.path.join(tmp, "x.bvh"), "--hold")
        check("--hold without --keyframes is a usage error", r.returncode != 0, r.stderr)
        r = run("export", src07, "--bvh", tmp)
        check("a folder as output is an error", r.returncode == 1 and "folder" in r.stderr,
              r.stderr)

        # Unwritable: a folder the unprivileged user cannot write; an existing file in it stays.
        ro = os.path.join(tmp, "readonly")
        os.mkdir(ro)
        target = os.path.join(ro, "out.bvh")
        with open(target, "w") as fh:
            fh.write("precious\n")
        os.chmod(ro, 0o555)
        os.chmod(target, 0o644)
        prefix = ()
        if os.getuid() == 0:
            prefix = ("setpriv", "--reuid=65534", "--regid=65534", "--clear-groups")
        r = run("export", src07, "--bvh", target, prefix=prefix)
        check("an unwritable folder: exit 1, names the file",
              r.returncode == 1 and "out.bvh" in r.stderr and "could not write" in r.stderr,
              (r.returncode, r.stderr))
        check("... the existing file is kept", open(target).read() == "precious\n")
        check("... no temp file left", os.listdir(ro) == ["out.bvh"], os.listdir(ro))
        os.chmod(ro, 0o755)

    else:
        # ---- Blender imports what we write (every shared walk, an ASF/AMC walk, glTF) ----
        blender = shutil.which("blender")
        if not blender:
            print("blender is not installed (script/bootstrap installs it)")
            sys.exit(1 if os.environ.get("CI") == "true" else 77)
        script = os.path.join(HERE, "blender_bvh_positions.py")
        cases = BVH_WALKS + AMC_WALKS + [GLTF]
        for rel in cases:
            path = clip(rel)
            src = link_into(tmp, path) if not rel.endswith(".glb") else path
            name = os.path.basename(src)
            doc = analysis(src)
            keys = [k["frame"] for k in doc["keyposes"]]
            out = os.path.join(tmp, name + ".keyframes.bvh")
            export(src, out, "--keyframes")
            if rel.endswith(".glb"):
                # The original's positions by the reference's FK of our BVH (checked against our
                # glTF reader in the core tests); height: ours.
                orig, height = refbvh.parse_bvh(out), doc["body_height"]
            else:
                orig = asfamc.load_clip(src)
                height = refbvh.rest_height(orig)[0]
            positions = os.path.join(tmp, name + ".blender.json")
            # The keyposes, then a frame midway between each two (the rebuilt, slerped frames).
            mids = [(a + c) // 2 for a, c in zip(keys, keys[1:]) if c - a >= 2]
            res = subprocess.run([blender, "-b", "--factory-startup", "--python", script, "--",
                                  out, positions, ",".join(map(str, keys + mids))],
                                 capture_output=True, text=True, timeout=300)
            check(name + ": Blender imports the BVH",
                  res.returncode == 0 and os.path.exists(positions),
                  res.stdout[-2000:] + res.stderr[-2000:])
            bl = json.load(open(positions))
            n = len(keys)
            written = refbvh.parse_bvh(out)
            w = by_name(written, written.forward_kinematics(frames=mids))
            mid_err = max(float(np.max(np.linalg.norm(np.array(bl["joints"][j][n:]) - w[j],
                                                      axis=-1)))
                          for j in bl["joints"]) / height
            check("%s: between keyposes Blender reads what the reference reads (%.2g)"
                  % (name, mid_err), mid_err < TOL)
            bl["joints"] = {j: v[:n] for j, v in bl["joints"].items()}
            bl["tails"] = {j: v[:n] for j, v in bl["tails"].items()}
            o = by_name(orig, orig.forward_kinematics(frames=keys))
            joints = [j.name for j in orig.joints if not j.is_end]
            check(name + ": a bone per joint", sorted(bl["joints"]) == sorted(joints),
                  (len(bl["joints"]), len(joints)))
            err = max(float(np.max(np.linalg.norm(np.array(bl["joints"][n]) - o[n], axis=-1)))
                      for n in joints) / height
            # End Sites: the tail of the bone they end (a zero-length one Blender lengthens).
            ends = [(j, orig.joints[j.parent].name) for j in orig.joints if j.is_end
                    and orig.joints[j.parent].name in bl["tails"]
                    and np.linalg.norm(j.offset) > 1e-3]
            tail_err = max([float(np.max(np.linalg.norm(np.array(bl["tails"][p]) - o[j.name],
                                                        axis=-1)))
                            for j, p in ends] or [0.0]) / height
            check("%s: Blender's joints at the %d keyposes are the original's (%.2g body heights;"
                  " %d End Sites %.2g)" % (name, len(keys), err, len(ends), tail_err),
                  err < TOL and tail_err < TOL)
    finish()
finally:
    shutil.rmtree(tmp, ignore_errors=True)
