#!/usr/bin/env python3
"""Writes the malformed BVH / ASF / AMC corpus and its manifest EXPECTED.tsv.

Every file is generated here from small hand-written skeletons (never from the real clips).
EXPECTED.tsv: file <TAB> expected line <TAB> expected text, where the text is a substring of the
ParseError message, or "warning:<code>" for files that must load with that warning.
*.amc files are read against ../asf/tiny.asf.
Run: python3 tests/data/malformed/make_corpus.py  (rewrites the folder's corpus files).
"""
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))

BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.033333
0 0 0 0 0 0 1 2 3
0 1 0 0 0 0 4 5 6
""".split("\n")[:-1]  # 20 lines


def edited(lines, repl=None):
    """The lines with 1-based line numbers replaced (None deletes, a list inserts several)."""
    out = []
    repl = repl or {}
    for i, ln in enumerate(lines, start=1):
        if i in repl:
            r = repl[i]
            if r is None:
                continue
            out.extend(r if isinstance(r, list) else [r])
        else:
            out.append(ln)
    return "\n".join(out) + "\n"


def bvh(repl=None):
    return edited(BVH, repl)


ASF = """# hand-made skeleton for the malformed corpus
:version 1.10
:name tiny
:units
  mass 1.0
  length 0.45
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name lfemur
    direction 0 -1 0
    length 7
    axis 0 0 20 XYZ
    dof rx ry rz
  end
  begin
    id 2
    name ltibia
    direction 0 -1 0
    length 7
    axis 0 0 20 XYZ
    dof rx
  end
:hierarchy
  begin
    root lfemur
    lfemur ltibia
  end
""".split("\n")[:-1]  # 34 lines


def asf(repl=None):
    return edited(ASF, repl)


AMC = """:FULLY-SPECIFIED
:DEGREES
1
root 0 10 0 0 0 0
lfemur 10 0 0
ltibia 20
2
root 0 10 1 0 0 0
lfemur 12 0 0
ltibia 25
""".split("\n")[:-1]  # 10 lines


def amc(repl=None):
    return edited(AMC, repl)


def deep_bvh(depth):
    lines = ["HIERARCHY", "ROOT j0", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for d in range(1, depth):
        lines += ["JOINT j%d" % d, "{", "OFFSET 0 1 0", "CHANNELS 1 Zrotation"]
    lines += ["}"] * depth
    lines += ["MOTION", "Frames: 1", "Frame Time: 0.01", " ".join(["0"] * (3 + depth - 1))]
    return "\n".join(lines) + "\n"


def deep_asf(depth):
    lines = [":version 1.10", ":root", "  order TX TY TZ RX RY RZ", "  axis XYZ",
             "  position 0 0 0", "  orientation 0 0 0", ":bonedata"]
    for d in range(depth):
        lines += ["  begin", "    name b%d" % d, "    direction 0 1 0", "    length 1",
                  "    axis 0 0 0 XYZ", "    dof rx", "  end"]
    lines += [":hierarchy", "  begin", "    root b0"]
    lines += ["    b%d b%d" % (d, d + 1) for d in range(depth - 1)]
    lines += ["  end"]
    return "\n".join(lines) + "\n"


rng = random.Random(20261212)
garbage = bytes([0x00, 0xFF, 0xFE]) + bytes(rng.randrange(256) for _ in range(509))

CASES = [
    # (file, content, line, expected)
    ("empty.bvh", "", 1, "expected 'HIERARCHY' at the start of the file, found end of file"),
    ("binary_garbage.bvh", garbage, 1, "expected 'HIERARCHY'"),
    ("no_hierarchy.bvh", bvh({1: None}), 1, "expected 'HIERARCHY' at the start of the file, found 'ROOT'"),
    ("no_root.bvh", bvh({2: "JOINT Hips"}), 2, "expected 'ROOT' after HIERARCHY, found 'JOINT'"),
    ("root_no_name.bvh", bvh({2: "ROOT"}), 3, "expected a joint name after ROOT, found '{'"),
    ("root_no_brace.bvh", bvh({3: None}), 3, "expected '{' after ROOT name, found 'OFFSET'"),
    ("joint_no_brace.bvh", bvh({7: None}), 7, "expected '{' after JOINT name, found 'OFFSET'"),
    ("missing_offset.bvh", bvh({4: None}), 4, "expected OFFSET in joint 'Hips', found 'CHANNELS'"),
    ("offset_bad_number.bvh", bvh({8: "    OFFSET 0 five 0"}), 8, "expected an OFFSET number, found 'five'"),
    ("offset_nan.bvh", bvh({8: "    OFFSET 0 nan 0"}), 8, "expected a finite number for an OFFSET number, found 'nan'"),
    ("offset_truncated.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0", 4, "expected an OFFSET number, found end of file"),
    ("channels_7.bvh", bvh({5: "  CHANNELS 7 Xposition Yposition Zposition Zrotation Xrotation Yrotation Xrotation"}), 5,
     "expected at most 6 channels per joint, found CHANNELS 7"),
    ("channels_negative.bvh", bvh({5: "  CHANNELS -1"}), 5, "expected a channel count after CHANNELS, found '-1'"),
    ("channels_count_word.bvh", bvh({5: "  CHANNELS six Xposition"}), 5, "expected a channel count after CHANNELS, found 'six'"),
    ("channel_unknown.bvh", bvh({9: "    CHANNELS 3 Zrotation Wrotation Yrotation"}), 9,
     "expected a channel name (Xposition ... Zrotation), channel 2 of 3, found 'Wrotation'"),
    ("channel_repeated.bvh", bvh({9: "    CHANNELS 3 Zrotation Zrotation Yrotation"}), 9, "expected each channel once per joint"),
    ("channels_fewer_than_count.bvh", bvh({5: "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation"}), 6,
     "channel 6 of 6, found 'JOINT'"),
    ("duplicate_joint.bvh", bvh({6: "  JOINT Hips"}), 6, "expected unique joint names, found 'Hips' a second time"),
    ("end_site_channels.bvh", bvh({12: ["      OFFSET 0 5 0", "      CHANNELS 1 Zrotation"]}), 13, "an End Site has no channels"),
    ("end_site_no_site.bvh", bvh({10: "    End"}), 11, "expected 'Site' after End, found '{'"),
    ("joint_in_end_site.bvh", bvh({12: ["      OFFSET 0 5 0", "      JOINT Head"]}), 13, "expected '}' closing End Site, found 'JOINT'"),
    ("missing_close_brace.bvh", bvh({15: None}), 15, "expected JOINT, End Site or '}', found 'MOTION'"),
    ("extra_close_brace.bvh", bvh({15: ["}", "}"]}), 16, "expected 'MOTION' after the hierarchy, found '}'"),
    ("second_root.bvh", bvh({15: ["}", "ROOT Other", "{", "  OFFSET 0 0 0", "}"]}), 16, "only one ROOT is supported"),
    ("misspelt_joint.bvh", bvh({6: "  JIONT Spine"}), 6, "expected JOINT, End Site or '}', found 'JIONT'"),
    ("offset_after_joint.bvh", bvh({14: ["  }", "  OFFSET 1 1 1"]}), 15, "OFFSET must come right after the joint's '{'"),
    ("hierarchy_truncated.bvh", "\n".join(BVH[:9]) + "\n", 10, "expected '}' closing joint 'Spine', found end of file"),
    ("no_channels_at_all.bvh", bvh({5: "  CHANNELS 0", 9: "    CHANNELS 0"}), 15, "expected at least one channel in HIERARCHY, found none"),
    ("no_motion.bvh", "\n".join(BVH[:15]) + "\n", 16, "expected 'MOTION' after the hierarchy, found end of file"),
    ("no_frames.bvh", bvh({17: None}), 17, "expected 'Frames:' after MOTION, found 'Frame'"),
    ("frames_word.bvh", bvh({17: "Frames: many"}), 17, "expected a frame count (an integer >= 0) after 'Frames:', found 'many'"),
    ("frames_negative.bvh", bvh({17: "Frames: -5"}), 17, "found '-5'"),
    ("frames_huge.bvh", bvh({17: "Frames: 999999999999"}), 17, "(ParseLimits::maxValues), found Frames: 999999999999 x 9 channels"),
    ("no_frame_time.bvh", bvh({18: None}), 18, "expected 'Frame Time:' after the frame count, found '0'"),
    ("frame_time_zero.bvh", bvh({18: "Frame Time: 0"}), 18, "expected a finite Frame Time > 0 (seconds per frame), found '0'"),
    ("frame_time_negative.bvh", bvh({18: "Frame Time: -0.033"}), 18, "found '-0.033'"),
    ("frame_time_nan.bvh", bvh({18: "Frame Time: nan"}), 18, "expected a finite Frame Time > 0"),
    ("frame_time_inf.bvh", bvh({18: "Frame Time: inf"}), 18, "expected a finite Frame Time > 0"),
    ("value_nan.bvh", bvh({19: "0 0 0 0 nan 0 1 2 3"}), 19, "expected a finite number that fits a float (frame 0, channel 5), found 'nan'"),
    ("value_inf.bvh", bvh({20: "0 1 0 0 0 0 4 -inf 6"}), 20, "(frame 1, channel 8), found '-inf'"),
    ("value_too_big.bvh", bvh({20: "0 1 0 0 0 0 4 5 1e300"}), 20, "fits a float (frame 1, channel 9), found '1e300'"),
    ("value_garbage.bvh", bvh({19: "0 0 0 0 0 0 1.2.3 2 3"}), 19, "expected a number (frame 0, channel 7), found '1.2.3'"),
    ("value_comma_decimal.bvh", bvh({19: "0 0 0 0 0 0 1,5 2 3"}), 19, "found '1,5'"),
    ("row_too_long.bvh", bvh({19: "0 0 0 0 0 0 1 2 3 4"}), 19, "expected the end of the frame row after 9 values, found '4'"),
    ("row_short_middle.bvh", bvh({19: "0 0 0 0 0 0 1 2"}), 19, "expected 9 values in the frame row, found 8"),
    ("deep_nesting_300.bvh", deep_bvh(300), 1 + 1 + 1 + 2 + 4 * 256 + 1 - 3, "(ParseLimits::maxDepth)"),
    ("crlf_bad_value.bvh", bvh({20: "0 1 0 0 0 0 4 x 6"}).replace("\n", "\r\n"), 20, "found 'x'"),
    ("cr_only_bad_value.bvh", bvh({19: "0 0 0 0 0 0 1 2 ?"}).replace("\n", "\r"), 19, "found '?'"),
    ("bom_tab_bad_offset.bvh", "\ufeff" + bvh({4: "\tOFFSET\t0\t0\t0x1"}), 4, "found '0x1'"),
    # Loaded with a warning.
    ("frames_short.bvh", bvh({17: "Frames: 5"}), 17, "warning:frames-short"),
    ("frames_huge_few_rows.bvh", bvh({17: "Frames: 100000000"}), 17, "warning:frames-short"),
    ("frames_extra.bvh", bvh({17: "Frames: 1"}), 20, "warning:frames-extra"),
    ("partial_last_row.bvh", bvh({20: "0 1 0 0"}), 20, "warning:partial-row"),
    # ASF
    ("empty.asf", "", 1, "found an empty file"),
    ("asf_binary_garbage.asf", garbage, 1, "expected an ASF section keyword"),
    ("asf_no_root.asf", asf({8: None, 9: None, 10: None, 11: None, 12: None}), 30, "expected a ':root' section, found none"),
    ("asf_no_bonedata.asf", "\n".join(ASF[:12]) + "\n:hierarchy\n  begin\n  end\n", 16, "expected a ':bonedata' section"),
    ("asf_no_hierarchy.asf", "\n".join(ASF[:29]) + "\n", 30, "expected a ':hierarchy' section"),
    ("asf_hierarchy_no_end.asf", "\n".join(ASF[:33]) + "\n", 34, "expected 'end' closing ':hierarchy'"),
    ("asf_bone_no_end.asf", asf({21: None}), 21, "expected 'end' closing the bone begun on line 14, found 'begin'"),
    ("asf_bone_no_direction.asf", asf({17: None}), 14, "expected a 'direction' in bone 'lfemur'"),
    ("asf_bone_no_name.asf", asf({16: None}), 14, "expected a 'name' in the bone"),
    ("asf_bad_direction.asf", asf({17: "    direction 0 -x 0"}), 17, "expected the bone direction, found '-x'"),
    ("asf_bad_dof.asf", asf({20: "    dof rx rw rz"}), 20, "expected a dof (rx ry rz tx ty tz l), found 'rw'"),
    ("asf_bad_axis_order.asf", asf({19: "    axis 0 0 20 XYQ"}), 19, "expected an axis order such as XYZ, found 'XYQ'"),
    ("asf_bad_root_order.asf", asf({9: "  order TX TY TZ RX RY RQ"}), 9, "expected a root dof (TX TY TZ RX RY RZ), found 'RQ'"),
    ("asf_bad_angle_unit.asf", asf({7: "  angle grad"}), 7, "expected 'deg' or 'rad' after 'angle', found 'grad'"),
    ("asf_unknown_child.asf", asf({33: "    lfemur lknee"}), 33, "expected a bone declared in :bonedata, found 'lknee'"),
    ("asf_unknown_parent.asf", asf({33: "    lthigh ltibia"}), 33, "expected a bone declared in :bonedata (or 'root'), found 'lthigh'"),
    ("asf_two_parents.asf", asf({33: ["    lfemur ltibia", "    root ltibia"]}), 34, "expected each bone to have one parent"),
    ("asf_duplicate_bone.asf", asf({24: "    name lfemur"}), 22, "expected unique bone names, found 'lfemur' a second time"),
    ("asf_text_before_section.asf", "hello\n" + asf(), 1, "expected an ASF section keyword such as ':version' or ':root', found 'hello'"),
    ("asf_deep_nesting_300.asf", deep_asf(300), 7 + 256 * 7 + 1, "(ParseLimits::maxDepth)"),
    # AMC, read against ../asf/tiny.asf
    ("amc_non_consecutive.amc", amc({7: "3"}), 7, "expected frame number 2 (frames must be consecutive), found 3"),
    ("amc_unknown_bone.amc", amc({9: "lthigh 12 0 0"}), 9, "expected a frame number or a bone named in the .asf, found 'lthigh'"),
    ("amc_too_few_values.amc", amc({5: "lfemur 10 0"}), 5, "expected 3 values for bone 'lfemur' (its dof count), found 2"),
    ("amc_too_many_values.amc", amc({6: "ltibia 20 1"}), 6, "expected 1 values for bone 'ltibia' (its dof count), found 2"),
    ("amc_bad_number.amc", amc({8: "root 0 10 1 0 zero 0"}), 8, "expected a number, found 'zero'"),
    ("amc_nan.amc", amc({8: "root 0 10 1 0 nan 0"}), 8, "expected a finite number for a number, found 'nan'"),
    ("amc_bone_before_frame.amc", amc({3: None}), 3, "expected a frame number before the first bone line, found 'root'"),
    ("amc_bone_twice.amc", amc({6: ["ltibia 20", "ltibia 21"]}), 7, "expected each bone once per frame"),
    ("amc_binary_garbage.amc", garbage, 1, "expected a frame number"),
    ("amc_frame_number_huge.amc", amc({3: "99999999999999999"}), 3, "expected a frame number between 0 and 2147483646"),
    ("amc_last_frame_number_max.amc", amc({7: "9223372036854775807"}), 7, "expected a frame number between 0 and"),
    ("amc_missing_bone.amc", amc({9: None}), 0, "warning:amc-bone-missing"),
]


def main():
    for name in os.listdir(HERE):
        if name.endswith((".bvh", ".asf", ".amc")):
            os.remove(os.path.join(HERE, name))
    with open(os.path.join(HERE, "EXPECTED.tsv"), "w", newline="\n") as man:
        man.write("# file\tline\texpected (ParseError message substring, or warning:<code>)\n")
        for name, content, line, expected in CASES:
            data = content if isinstance(content, bytes) else content.encode("utf-8")
            with open(os.path.join(HERE, name), "wb") as fh:
                fh.write(data)
            man.write("%s\t%d\t%s\n" % (name, line, expected))
    print("wrote %d files" % len(CASES))


if __name__ == "__main__":
    main()
