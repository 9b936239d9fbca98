#!/usr/bin/env python3
"""Writes a long BVH by concatenating the motion rows of real clips that share one hierarchy.

    make_hour_clip.py MOCAP_BVH_DIR OUT.bvh FRAMES

Uses the CMU Daz-friendly clips (same 43-joint hierarchy): the first clip's HIERARCHY, then the
MOTION rows of every such clip (each without its inserted T-pose row) repeated until FRAMES.
The file is written at benchmark time and deleted afterwards; nothing is stored in the repo."""
import os
import sys


def split(path):
    with open(path) as fh:
        text = fh.read()
    head, motion = text.split("MOTION", 1)
    lines = motion.strip().splitlines()
    frame_time = lines[1]
    return head, frame_time, lines[2:]


def main():
    folder, out, frames = sys.argv[1], sys.argv[2], int(sys.argv[3])
    clips = [os.path.join(folder, n) for n in sorted(os.listdir(folder)) if n.endswith(".bvh")]
    head0 = None
    rows = []
    for c in clips:
        head, ft, r = split(c)
        if head0 is None:
            head0, ft0 = head, ft
        if head.split() == head0.split() or [t for t in head.split() if not t[0].isdigit() and t[0] != '-'] == \
                [t for t in head0.split() if not t[0].isdigit() and t[0] != '-']:
            rows.extend(r[1:])  # skip the inserted T-pose
    with open(out, "w") as fh:
        fh.write(head0 + "MOTION\nFrames: %d\n%s\n" % (frames, ft0))
        written = 0
        while written < frames:
            chunk = rows[:frames - written]
            fh.write("\n".join(chunk) + "\n")
            written += len(chunk)


if __name__ == "__main__":
    main()
