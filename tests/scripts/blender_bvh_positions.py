# Run inside Blender (headless): blender -b --factory-startup --python THIS -- IN.bvh OUT.json F1,F2,…
# Imports IN.bvh with Blender's own BVH importer (no axis conversion: forward Y, up Z, scale 1) and
# writes the armature's joint world positions — each bone's head, and each bone's tail where the
# bone ends in the file's End Site — at the given 0-based file frames (scene frame 1 + f):
# {"frames": [...], "joints": {name: [[x, y, z] per frame]}, "tails": {name: [...]}}.
import builtins
import json
import sys

# Debian's Blender 3.4.1 BVH importer opens files with mode 'rU', which Python 3.11 refuses.
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str):
        mode = mode.replace("U", "")
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_u

import bpy  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:]
bvh_path, out_path, frames_arg = argv[0], argv[1], argv[2]
frames = [int(f) for f in frames_arg.split(",") if f]

for ob in list(bpy.data.objects):
    bpy.data.objects.remove(ob, do_unlink=True)
bpy.ops.import_anim.bvh(filepath=bvh_path, axis_forward="Y", axis_up="Z", global_scale=1.0,
                        frame_start=1, use_fps_scale=False, update_scene_fps=False,
                        update_scene_duration=True, rotate_mode="NATIVE")
arm = next(ob for ob in bpy.context.scene.objects if ob.type == "ARMATURE")
# Bones that end in an End Site: the importer sets their tail at it (no children joints).
tails = [b.name for b in arm.data.bones if not b.children]
heads = {b.name: [] for b in arm.pose.bones}
tail_pos = {n: [] for n in tails}
scene = bpy.context.scene
for f in frames:
    scene.frame_set(1 + f)
    for pb in arm.pose.bones:
        heads[pb.name].append(list(arm.matrix_world @ pb.head))
        if pb.name in tail_pos:
            tail_pos[pb.name].append(list(arm.matrix_world @ pb.tail))
with _open(out_path, "w") as out:
    json.dump({"frames": frames, "joints": heads, "tails": tail_pos,
               "fps": scene.render.fps, "frame_end": scene.frame_end}, out)
print("blender_bvh_positions: %d bones, %d frames" % (len(heads), len(frames)))
