#!/usr/bin/env python3
"""Makes a synthetic library of N clips from the shared clips, for the library benchmark.

    make_library.py MOCAP_DIR OUT_DIR [--clips 2500] [--seed 7]

Each clip is a variant of a shared clip: a random window of 300-1,500 frames, at the file's
rate or (BVH) resampled to half of it (every second frame, twice the frame time). No two files are identical (each
(source, start, length, step) is used once). BVH variants go to OUT/bvh/, Bandai Namco ones to
OUT/bvh-other/, AMC variants to OUT/asf-amc/ beside a copy of their subject's .asf. Nothing of
this is kept in the repository."""
import argparse
import glob
import os
import random
import shutil


def read_bvh(path):
    with open(path, newline="") as fh:
        lines = fh.read().splitlines()
    m = next(i for i, l in enumerate(lines) if l.strip() == "MOTION")
    frame_time = float(lines[m + 2].split(":")[1])
    rows = [l for l in lines[m + 3:] if l.strip()]
    return lines[:m + 1], frame_time, rows


def read_amc(path):
    with open(path, newline="") as fh:
        lines = fh.read().splitlines()
    header, frames, cur = [], [], None
    for l in lines:
        s = l.strip()
        if s.isdigit():
            cur = []
            frames.append(cur)
        elif cur is None:
            header.append(l)
        else:
            cur.append(l)
    return header, frames


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mocap")
    ap.add_argument("out")
    ap.add_argument("--clips", type=int, default=2500)
    ap.add_argument("--seed", type=int, default=7)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    sources = []
    for sub in ("bvh", "bvh-other"):
        for p in sorted(glob.glob(os.path.join(a.mocap, sub, "*.bvh"))):
            sources.append(("bvh", sub, p, read_bvh(p)))
    for p in sorted(glob.glob(os.path.join(a.mocap, "asf-amc", "*.amc"))):
        sources.append(("amc", "asf-amc", p, read_amc(p)))
    for sub in ("bvh", "bvh-other", "asf-amc"):
        os.makedirs(os.path.join(a.out, sub), exist_ok=True)
    for asf in glob.glob(os.path.join(a.mocap, "asf-amc", "*.asf")):
        shutil.copy(asf, os.path.join(a.out, "asf-amc"))
    used = set()
    frames_total = 0
    made = 0
    while made < a.clips:
        kind, sub, path, data = rng.choice(sources)
        n = len(data[2]) if kind == "bvh" else len(data[1])
        step = rng.choice((1, 1, 2)) if kind == "bvh" else 1  # AMC carries no frame rate
        if n // step < 300:
            step = 1
        # Short sources give windows down to 100 frames, so that each has many distinct ones.
        length = min(rng.randint(300, 1500), rng.randint(min(100, n), n // step))
        start = rng.randint(0, n - length * step)
        key = (path, start, length, step)
        if key in used:
            continue
        used.add(key)
        stem = os.path.splitext(os.path.basename(path))[0]
        name = "%s_v%04d" % (stem, made)
        if kind == "bvh":
            header, frame_time, rows = data
            picked = rows[start:start + length * step:step]
            text = "\n".join(header + ["Frames: %d" % len(picked),
                                       "Frame Time: %.8f" % (frame_time * step)] + picked) + "\n"
            out = os.path.join(a.out, sub, name + ".bvh")
        else:
            header, frames = data
            picked = frames[start:start + length * step:step]
            body = []
            for i, f in enumerate(picked):
                body.append(str(i + 1))
                body.extend(f)
            text = "\n".join(header + body) + "\n"
            out = os.path.join(a.out, sub, name + ".amc")
        with open(out, "w", newline="") as fh:
            fh.write(text)
        frames_total += len(picked)
        made += 1
    print("%d clips, %d frames in %s" % (made, frames_total, a.out))


if __name__ == "__main__":
    main()
