#!/usr/bin/env python3
"""Writes the hand-made seeds of the fuzz corpus: tests/data/fuzz/<harness>/seed-*.

Each harness's folder also holds the inputs libFuzzer kept (tests/fuzz/run_fuzz.sh, -merge=1,
named by their SHA-1); both kinds are fed to the harness functions by
tests/core/test_fuzz_corpus.cpp in every build. Seeds are written here from hand-made text and
bytes, never from the real clips.
Run: python3 tests/data/fuzz/make_seeds.py  (rewrites the seed-* files, keeps the others).
"""
import glob
import json
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    d = os.path.join(HERE, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogateescape")
    with open(os.path.join(d, "seed-" + name), "wb") as fh:
        fh.write(data)


def clear_seeds():
    for f in glob.glob(os.path.join(HERE, "*", "seed-*")):
        os.remove(f)


TRUTH = {"format": "keypose-truth", "version": 1, "clip": "07_01.bvh", "category": "walk",
         "frames": [55, 121, 186, 250], "span": [39, 266], "made_by": "hand",
         "method": "heel strikes"}


def truth_seeds():
    t = "fuzz_truth"
    write(t, "valid", json.dumps(TRUTH, indent=1))
    write(t, "valid-tolerance", json.dumps(dict(TRUTH, frames=[7], tolerance=2.5)))
    write(t, "valid-empty-span", json.dumps(dict(TRUTH, frames=[], span=[0, 10], tolerance=1)))
    write(t, "no-span", json.dumps({k: v for k, v in TRUTH.items() if k != "span"}))
    write(t, "span-huge", json.dumps(TRUTH).replace("[39, 266]", "[-1e308, 1e999]"))
    write(t, "span-float", json.dumps(dict(TRUTH, span=[39.5, 266.25])))
    write(t, "frames-descending", json.dumps(dict(TRUTH, frames=[9, 3])))
    write(t, "frames-duplicate", json.dumps(dict(TRUTH, frames=[3, 3, 9])))
    write(t, "frames-negative", json.dumps(dict(TRUTH, frames=[-1, 3])))
    write(t, "frames-huge", json.dumps(dict(TRUTH, frames=[1, 18446744073709551615])))
    write(t, "frames-float", json.dumps(dict(TRUTH, frames=[1.5, 3])))
    write(t, "frames-object", json.dumps(dict(TRUTH, frames={"a": 1})))
    write(t, "format-number", json.dumps(dict(TRUTH, format=5)))
    write(t, "version-2", json.dumps(dict(TRUTH, version=2)))
    write(t, "version-float", json.dumps(dict(TRUTH, version=1.0)))
    write(t, "made-by-empty", json.dumps(dict(TRUTH, made_by="")))
    write(t, "clip-number", json.dumps(dict(TRUTH, clip=7)))
    write(t, "tolerance-zero", json.dumps(dict(TRUTH, tolerance=0)))
    write(t, "tolerance-inf", json.dumps(TRUTH)[:-1] + ', "tolerance": 1e999}')
    write(t, "span-reversed", json.dumps(dict(TRUTH, span=[266, 39])))
    write(t, "span-short", json.dumps(dict(TRUTH, span=[39])))
    write(t, "key-escaped", json.dumps(TRUTH).replace('"frames"', '"fr\\u0061mes"'))
    write(t, "nested-keys", '{"x": {"frames": "no"}, ' + json.dumps(TRUTH)[1:])
    write(t, "deep", "[" * 5000 + "]" * 5000)
    write(t, "bad-utf8", json.dumps(TRUTH).replace("hand", "h\udcffnd"))
    write(t, "truncated", json.dumps(TRUTH)[:60])
    write(t, "not-object", "[1, 2, 3]")
    write(t, "empty", "")


EDITS = {"format": "keypose-edits", "version": 1, "clip": "07_01.bvh", "added": [143],
         "removed": [186]}


def edits_seeds():
    t = "fuzz_edits"
    write(t, "valid", json.dumps(EDITS, indent=2))
    write(t, "same-frame-both", json.dumps(dict(EDITS, added=[5], removed=[5])))
    write(t, "no-lists", json.dumps({"format": "keypose-edits"}))
    write(t, "format-number", json.dumps(dict(EDITS, format=5)))
    write(t, "format-null", json.dumps(dict(EDITS, format=None)))
    write(t, "added-object", json.dumps(dict(EDITS, added={"1": 2})))
    write(t, "added-huge", json.dumps(dict(EDITS, added=[1000000001])))
    write(t, "added-u64", '{"format": "keypose-edits", "added": [18446744073709551615]}')
    write(t, "added-negative", json.dumps(dict(EDITS, removed=[-3])))
    write(t, "added-float", json.dumps(dict(EDITS, added=[2.0])))
    write(t, "added-string", json.dumps(dict(EDITS, added=["2"])))
    write(t, "deep", '{"format": "keypose-edits", "x": ' + "[" * 3000 + "]" * 3000 + "}")
    write(t, "number-overflow", '{"format": "keypose-edits", "added": [-1e400]}')
    write(t, "truncated", json.dumps(EDITS)[:40])
    write(t, "empty", "")


MAPPINGS = {"version": 1, "mappings": {
    "0123456789abcdef": {"LWrist": "LeftHand", "RWrist": "RightHand", "Pelvis": "Hips"},
    "fedcba9876543210": {"Head": "Head"}}}


def role_mapping_seeds():
    t = "fuzz_role_mappings"
    write(t, "valid", json.dumps(MAPPINGS, indent=2))
    write(t, "unknown-role", json.dumps({"mappings": {"a": {"Tail": "Hips"}}}))
    write(t, "unknown-joint", json.dumps({"mappings": {"a": {"LWrist": "NoSuchJoint"}}}))
    write(t, "joint-number", json.dumps({"mappings": {"a": {"LWrist": 3}}}))
    write(t, "mapping-array", json.dumps({"mappings": {"a": ["LeftHand", "Hips"]}}))
    write(t, "mapping-string", json.dumps({"mappings": {"a": "Hips"}}))
    write(t, "mappings-array", json.dumps({"mappings": [1, 2]}))
    write(t, "every-role-one-joint", json.dumps({"mappings": {"a": {r: "Hips" for r in (
        "LShoulder RShoulder LElbow RElbow LWrist RWrist LFinger RFinger LKnee RKnee LAnkle "
        "RAnkle LToe RToe Neck Head Pelvis").split()}}}))
    write(t, "swapped-sides", json.dumps({"mappings": {"a": {
        "LWrist": "RightHand", "RWrist": "LeftHand", "LAnkle": "RightFoot",
        "RAnkle": "LeftFoot"}}}))
    write(t, "empty-names", json.dumps({"mappings": {"": {"": ""}}}))
    write(t, "number-overflow", '{"version": 1e999, "mappings": {}}')
    write(t, "not-object", "42")
    write(t, "empty-object", "{}")
    write(t, "truncated", json.dumps(MAPPINGS)[:50])


def edit_script_seeds():
    t = "fuzz_edit_script"
    write(t, "valid", '# edits\nbvh/07_01.bvh +12\n"walk 01.bvh" -7  # drop\n\nx.bvh reset\n')
    write(t, "escapes", '"a \\"q\\" \\\\ b.bvh" +1\r\n"#x" -0\n')
    write(t, "int-max", "x +2147483647\n")
    write(t, "out-of-range", "x +2147483648\n")
    write(t, "huge", "x -" + "9" * 40 + "\n")
    write(t, "trailing", "x +1 +2\n")
    write(t, "unterminated", '"walk 01.bvh +12\n')
    write(t, "bad-escape", '"a\\q" +1\n')
    write(t, "no-action", "x\n")
    write(t, "bare-quote", 'a"b +1\n')
    write(t, "empty-quoted", '"" +1\n')
    write(t, "control-bytes", b"x +1 \x00\x01\xff\n\tx\t-2\t#\n")
    write(t, "crlf-only", "\r\n\r\n")


def analyze_seed(flags, frames, frame_time, lead_in=0, lead_out=0, params=b"", rest=b""):
    out = struct.pack("<BHfBB", flags, frames, frame_time, lead_in, lead_out)
    if flags & 0x20:
        out += params + b"\0"
    return out + rest


def cells(*triples):  # (frame, channel, value) cells overwritten in the demo walk
    return b"".join(struct.pack("<HBf", f, c, v) for f, c, v in triples)


def joint(parent, mask, offset, name):
    return struct.pack("<BBfffB", parent, mask, *offset, name)


def analyze_seeds():
    t = "fuzz_analyze"
    nan, inf = float("nan"), float("inf")
    write(t, "demo-walk", analyze_seed(0x00, 512, 1 / 120))
    write(t, "demo-walk-30fps", analyze_seed(0x00, 300, 1 / 30))
    write(t, "demo-detect-leads", analyze_seed(0x00, 400, 1 / 120, 0, 0))
    write(t, "demo-drop-leads", analyze_seed(0x00, 400, 1 / 120, 5, 7))
    write(t, "demo-no-height-norm", analyze_seed(0x10, 400, 1 / 120))
    write(t, "demo-nan-cell", analyze_seed(0x00, 200, 1 / 120, rest=cells((10, 3, nan))))
    write(t, "demo-inf-cell", analyze_seed(0x00, 200, 1 / 120, rest=cells((0, 0, inf))))
    write(t, "demo-huge-cells", analyze_seed(0x00, 200, 1 / 120, rest=cells(
        (50, 0, 3e38), (51, 0, -3e38), (52, 4, 1e30))))
    write(t, "demo-denormal-cells", analyze_seed(0x00, 200, 1 / 120, rest=cells(
        (50, 5, 1e-45), (51, 6, -1e-40))))
    write(t, "demo-scaled-huge", analyze_seed(0x08, 200, 1 / 120, rest=struct.pack("<ff", 1e36, 0)))
    write(t, "demo-scaled-zero", analyze_seed(0x08, 200, 1 / 120, rest=struct.pack("<ff", 0, 0)))
    write(t, "demo-scaled-denormal", analyze_seed(0x08, 200, 1 / 120,
                                                  rest=struct.pack("<ff", 1e-44, 1e-45)))
    write(t, "raw-zeros", analyze_seed(0x0c, 100, 1 / 120))
    write(t, "raw-floats", analyze_seed(0x0c, 64, 1 / 60, rest=struct.pack(
        "<8f", 1.0, -2.5, 1e20, 1e-30, 0.0, -0.0, 7.0, 3e38)))
    write(t, "raw-nan", analyze_seed(0x0c, 64, 1 / 60, rest=struct.pack("<f", nan)))
    write(t, "frame-time-nan", analyze_seed(0x00, 100, nan))
    write(t, "frame-time-negative", analyze_seed(0x00, 100, -1 / 120))
    write(t, "frame-time-tiny", analyze_seed(0x00, 100, 1e-5))
    write(t, "frame-time-long", analyze_seed(0x00, 100, 10.0))
    write(t, "frames-0", analyze_seed(0x00, 0, 1 / 120))
    write(t, "frames-3", analyze_seed(0x00, 3, 1 / 120))
    write(t, "frames-5", analyze_seed(0x00, 5, 1 / 120))
    write(t, "params", analyze_seed(0x20, 300, 1 / 120,
                                    params=b"fc=4;fmax=2;fmin=0.5;rf=0.8;k=1;fps=60"))
    write(t, "params-bad", analyze_seed(0x20, 300, 1 / 120, params=b"fc=-1"))
    write(t, "params-map", analyze_seed(0x20, 300, 1 / 120,
                                        params=b"map.LWrist=LeftHand;map.Head=Neck"))
    write(t, "params-map-unknown", analyze_seed(0x20, 300, 1 / 120, params=b"map.LWrist=Nope"))
    write(t, "params-k-tiny", analyze_seed(0x20, 300, 1 / 120, params=b"k=1e-300;leadin=400"))
    chain = b"".join(joint(max(j - 1, 0), 0x38 | (0x07 if j == 0 else 0),
                           (0.0, 5.0 if j else 0.0, 0.0), j) for j in range(6))
    write(t, "own-chain", analyze_seed(0x03, 100, 1 / 120, rest=bytes([5]) + chain +
                                       struct.pack("<4f", 10, 20, 30, 1)))
    body = [(0, 0x3f, (0, 0, 0), 0), (0, 0x38, (0, 5, 0), 1), (1, 0x38, (0, 5, 0), 2),
            (2, 0x38, (0, 3, 0), 3), (3, 0x38, (0, 3, 0), 4), (2, 0x38, (2, 3, 0), 6),
            (5, 0x38, (0, -6, 0), 7), (6, 0x38, (0, -6, 0), 8), (2, 0x38, (-2, 3, 0), 10),
            (8, 0x38, (0, -6, 0), 11), (9, 0x38, (0, -6, 0), 12), (0, 0x38, (1, 0, 0), 13),
            (11, 0x38, (0, -8, 0), 14), (12, 0x38, (0, -8, 0), 15), (0, 0x38, (-1, 0, 0), 17),
            (14, 0x38, (0, -8, 0), 18), (15, 0x38, (0, -8, 0), 19)]
    write(t, "own-body", analyze_seed(0x03, 200, 1 / 120, rest=bytes([len(body) - 1]) + b"".join(
        joint(*j) for j in body) + struct.pack("<6f", 1, -3, 0.5, 40, -7, 0.25)))
    write(t, "own-nan-offset", analyze_seed(0x03, 50, 1 / 120, rest=bytes([1]) + joint(
        0, 0x3f, (0, 0, 0), 0) + joint(0, 0x38, (nan, 1, 0), 4)))
    write(t, "own-no-channels", analyze_seed(0x03, 50, 1 / 120, rest=bytes([2]) + joint(
        0, 0, (0, 0, 0), 0) + joint(0, 0, (0, 1, 0), 4) + joint(1, 0, (0, 1, 0), 3)))


# ---- FBX: small scenes written here, ASCII (7400 and the 6100 layout) and binary (7400 with
# 32-bit record headers, 7500 with 64-bit ones; arrays raw and zlib'd). ----------------------

def fbx_ascii(stack_curves=True, extra_objects="", extra_links="", take2=True):
    out = ["; FBX 7.4.0 project file", "FBXHeaderExtension:  {", "\tFBXVersion: 7400", "}",
           "GlobalSettings:  {", "\tProperties70:  {", '\t\tP: "UpAxis", "int", "Integer", "",1',
           '\t\tP: "UnitScaleFactor", "double", "Number", "",1',
           '\t\tP: "TimeMode", "enum", "", "",6', "\t}", "}",
           "Definitions:  {", "}", "Objects:  {"]
    out += ['\tModel: 10, "Model::Hips", "LimbNode" {', "\t\tProperties70:  {",
            '\t\t\tP: "Lcl Translation", "Lcl Translation", "", "A",0,100,0',
            '\t\t\tP: "PreRotation", "Vector3D", "Vector", "",0,0,90',
            '\t\t\tP: "RotationOrder", "enum", "", "",4', "\t\t}", "\t}",
            '\tModel: 11, "Model::Spine", "LimbNode" {', "\t\tProperties70:  {",
            '\t\t\tP: "Lcl Translation", "Lcl Translation", "", "A",0,10,0',
            '\t\t\tP: "RotationPivot", "Vector3D", "Vector", "",0,0.5,0',
            '\t\t\tP: "Lcl Scaling", "Lcl Scaling", "", "A",0.5,0.5,0.5',
            '\t\t\tP: "InheritType", "enum", "", "",2', "\t\t}", "\t}",
            '\tModel: 12, "Model::Head_end", "LimbNode" {', "\t\tProperties70:  {",
            '\t\t\tP: "Lcl Translation", "Lcl Translation", "", "A",0,20,0', "\t\t}", "\t}"]
    if take2:
        out += ['\tAnimationStack: 20, "AnimStack::Take 001", "" {', "\t}",
                '\tAnimationLayer: 21, "AnimLayer::BaseLayer", "" {', "\t}"]
    out += ['\tAnimationStack: 30, "AnimStack::mixamo.com", "" {', "\t\tProperties70:  {",
            '\t\t\tP: "LocalStop", "KTime", "Time", "",46186158000', "\t\t}", "\t}",
            '\tAnimationLayer: 31, "AnimLayer::BaseLayer", "" {', "\t}",
            '\tAnimationCurveNode: 32, "AnimCurveNode::R", "" {', "\t\tProperties70:  {",
            '\t\t\tP: "d|X", "Number", "", "A",0', "\t\t}", "\t}"]
    if stack_curves:
        out += ['\tAnimationCurve: 33, "AnimCurve::", "" {', "\t\tKeyTime: *3 {",
                "\t\t\ta: 0,23093079000,46186158000", "\t\t}", "\t\tKeyValueFloat: *3 {",
                "\t\t\ta: 0,45,90", "\t\t}", "\t\tKeyAttrFlags: *2 {", "\t\t\ta: 1028,2",
                "\t\t}", "\t\tKeyAttrRefCount: *2 {", "\t\t\ta: 1,2", "\t\t}", "\t}"]
    out += [extra_objects, "}", "Connections:  {", '\tC: "OO",10,0', '\tC: "OO",11,10',
            '\tC: "OO",12,11', '\tC: "OO",21,20', '\tC: "OO",31,30', '\tC: "OO",32,31',
            '\tC: "OP",32,11, "Lcl Rotation"', '\tC: "OP",33,32, "d|X"', extra_links, "}", ""]
    return "\n".join(out)


FBX6 = """; FBX 6.1.0 project file
FBXHeaderExtension:  {
	FBXVersion: 6100
}
Objects:  {
	Model: "Model::Bone001", "Limb" {
		Properties60:  {
			Property: "Lcl Translation", "Lcl Translation", "A+",1,2,3
			Property: "RotationOrder", "enum", "",5
		}
	}
	Model: "Model::Bone002", "LimbNode" {
		Properties60:  {
			Property: "Lcl Translation", "Lcl Translation", "A+",10,0,0
		}
	}
	GlobalSettings:  {
		Properties60:  {
			Property: "UpAxis", "int", "",2
			Property: "TimeMode", "enum", "",14
			Property: "CustomFrameRate", "double", "",12.5
		}
	}
}
Connections:  {
	Connect: "OO", "Model::Bone001", "Model::Scene"
	Connect: "OO", "Model::Bone002", "Model::Bone001"
}
Takes:  {
	Take: "Take 001" {
		LocalTime: 0,46186158000
		Model: "Model::Bone001" {
			Channel: "Transform" {
				Channel: "R" {
					Channel: "Z" {
						Default: 0
						KeyCount: 4
						Key: 0,0,U,a,n,11546539500,10,U,s,0,0,r,0.333,
						23093079000,20,C,n,46186158000,40,L
					}
				}
			}
		}
	}
}
"""


def fbx_binary(version, compress):
    wide = version >= 7500
    hw = 8 if wide else 4

    def prop(v):
        if isinstance(v, str):
            b = v.encode("latin-1")
            return b"S" + struct.pack("<I", len(b)) + b
        if isinstance(v, float):
            return b"D" + struct.pack("<d", v)
        if isinstance(v, int):
            return b"L" + struct.pack("<q", v)
        kind, values = v  # ("f" | "d" | "l" | "i", [...])
        raw = struct.pack("<%d%s" % (len(values), {"f": "f", "d": "d", "l": "q", "i": "i"}[kind]),
                          *values)
        data = zlib.compress(raw) if compress else raw
        return kind.encode() + struct.pack("<III", len(values), 1 if compress else 0,
                                           len(data)) + data

    def node(name, props=(), children=(), at=0):
        body_props = b"".join(prop(p) for p in props)
        header = hw * 3 + 1 + len(name)
        kids = b""
        offset = at + header + len(body_props)
        for c in children:
            k = node(*c, at=offset)
            kids += k
            offset += len(k)
        if children:
            kids += b"\0" * (hw * 3 + 1)
        end = at + header + len(body_props) + len(kids)
        fmt = "<QQQ" if wide else "<III"
        return (struct.pack(fmt, end, len(props), len(body_props)) + bytes([len(name)])
                + name.encode() + body_props + kids)

    def p70(*items):
        return ("Properties70", (), [("P", it) for it in items])

    top = [
        ("FBXHeaderExtension", (), [("FBXVersion", (version,))]),
        ("GlobalSettings", (), [p70(("UpAxis", "int", "Integer", "", 1),
                                    ("TimeMode", "enum", "", "", 11),
                                    ("UnitScaleFactor", "double", "Number", "", 100.0))]),
        ("Objects", (), [
            ("Model", (100, "Root\x00\x01Model", "Null"), [p70(
                ("Lcl Scaling", "Lcl Scaling", "", "A", 0.01, 0.01, 0.01))]),
            ("Model", (101, "Hips\x00\x01Model", "LimbNode"), [p70(
                ("Lcl Translation", "Lcl Translation", "", "A", 0.0, 90.0, 0.0),
                ("PostRotation", "Vector3D", "Vector", "", 0.0, 30.0, 0.0))]),
            ("Model", (102, "Leg\x00\x01Model", "LimbNode"), [p70(
                ("Lcl Translation", "Lcl Translation", "", "A", 10.0, -40.0, 0.0))]),
            ("AnimationStack", (200, "Walk\x00\x01AnimStack", ""), [p70(
                ("LocalStart", "KTime", "Time", "", 0),
                ("LocalStop", "KTime", "Time", "", 46186158000 // 2))]),
            ("AnimationLayer", (201, "Base\x00\x01AnimLayer", ""), []),
            ("AnimationCurveNode", (202, "T\x00\x01AnimCurveNode", ""), []),
            ("AnimationCurve", (203, "\x00\x01AnimCurve", ""), [
                ("KeyTime", (("l", [0, 46186158000 // 4, 46186158000 // 2]),)),
                ("KeyValueFloat", (("f", [90.0, 95.0, 90.0]),))]),
        ]),
        ("Connections", (), [("C", ("OO", 100, 0)), ("C", ("OO", 101, 100)),
                             ("C", ("OO", 102, 101)), ("C", ("OO", 201, 200)),
                             ("C", ("OO", 202, 201)), ("C", ("OP", 202, 101, "Lcl Translation")),
                             ("C", ("OP", 203, 202, "d|Y"))]),
    ]
    out = b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", version)
    for t in top:
        out += node(*t, at=len(out))
    return out + b"\0" * (hw * 3 + 1) + b"\0" * 16


def fbx_seeds():
    t = "fuzz_fbx"
    write(t, "ascii-mixamo", fbx_ascii())
    write(t, "ascii-one-take", fbx_ascii(take2=False))
    write(t, "ascii-no-curves", fbx_ascii(stack_curves=False))
    write(t, "ascii-custom-rate", fbx_ascii().replace(
        '"TimeMode", "enum", "", "",6',
        '"TimeMode", "enum", "", "",14\n\t\tP: "CustomFrameRate", "double", "Number", "",7.5'))
    # Found by the first fuzz_fbx run: an enum beyond int (UBSan: float-cast-overflow).
    write(t, "ascii-huge-enum", fbx_ascii().replace('"UpAxis", "int", "Integer", "",1',
                                                    '"UpAxis", "int", "Integer", "",7.06502e+16')
          .replace('"RotationOrder", "enum", "", "",4', '"RotationOrder", "enum", "", "",-1e300'))
    write(t, "ascii-mesh-only", fbx_ascii().replace('"LimbNode"', '"Mesh"'))
    write(t, "ascii-6100", FBX6)
    write(t, "ascii-6100-no-takes", FBX6[:FBX6.index("Takes:")])
    write(t, "ascii-truncated", fbx_ascii()[:700])
    write(t, "binary-7400-raw", fbx_binary(7400, False))
    write(t, "binary-7400-zlib", fbx_binary(7400, True))
    write(t, "binary-7500-raw", fbx_binary(7500, False))
    write(t, "binary-7700-zlib", fbx_binary(7700, True))
    write(t, "binary-truncated", fbx_binary(7400, True)[:300])


if __name__ == "__main__":
    clear_seeds()
    truth_seeds()
    edits_seeds()
    role_mapping_seeds()
    edit_script_seeds()
    analyze_seeds()
    fbx_seeds()
    for d in sorted(glob.glob(os.path.join(HERE, "fuzz_*"))):
        print(os.path.basename(d), len(os.listdir(d)), "files")
