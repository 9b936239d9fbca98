#!/usr/bin/env python3
"""World joint positions from the Python reference (/work/shared/reference bvh.py / asfamc.py),
for the C++ forward-kinematics test.

    fk_reference.py REFERENCE_DIR CLIP(.bvh|.amc) [ASF] OUT FRAME [FRAME ...]

Motion values are rounded to float32 first, as keypose stores them, so that both sides start
from the same numbers. OUT gets one line per (frame, joint): "frame name x y z" (repr floats).
Exit 2 if numpy/scipy or the reference are missing.
"""
import sys

try:
    import numpy as np
except ImportError:
    print("numpy missing", file=sys.stderr)
    sys.exit(2)


def main():
    ref = sys.argv[1]
    sys.path.insert(0, ref)
    try:
        import bvh as bvhmod
    except ImportError as e:
        print("reference missing: %s" % e, file=sys.stderr)
        sys.exit(2)
    clip = sys.argv[2]
    args = sys.argv[3:]
    if clip.lower().endswith(".amc"):
        try:
            import asfamc
        except ImportError as e:
            print("reference missing: %s" % e, file=sys.stderr)
            sys.exit(2)
        asf, out, frames = args[0], args[1], [int(f) for f in args[2:]]
        orig = asfamc.parse_amc

        def rounded(path, bones):
            fr = orig(path, bones)
            return [{k: [float(np.float32(x)) for x in v] for k, v in f.items()} for f in fr]

        asfamc.parse_amc = rounded
        b = asfamc.load_asf_amc(asf, clip, 120.0)
        # asfamc converts C·M·Cᵀ to Euler angles in float64; keep those as they are.
    else:
        out, frames = args[0], [int(f) for f in args[1:]]
        b = bvhmod.parse_bvh(clip)
        b.motion = b.motion.astype(np.float32).astype(np.float64)
    pos = b.forward_kinematics(frames=frames)
    with open(out, "w") as fh:
        for fi, f in enumerate(frames):
            for ji, jt in enumerate(b.joints):
                p = pos[fi, ji]
                fh.write("%d %s %r %r %r\n" % (f, jt.name, float(p[0]), float(p[1]), float(p[2])))


if __name__ == "__main__":
    main()
