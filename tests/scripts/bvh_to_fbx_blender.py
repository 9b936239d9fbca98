# Converts BVH clips to FBX with Blender's own importer and exporter (the FBX round-trip test,
# tests/core/test_fbx_blender.cpp). Run headless:
#   blender -b --factory-startup --python-exit-code 1 --python bvh_to_fbx_blender.py -- IN.bvh OUT.fbx ...
# The BVH keeps its frame rate (update_scene_fps) and every frame is exported as a key
# (bake_anim_simplify_factor 0: no key reduction), Y up as in the BVH.
import builtins
import sys

import bpy

# Debian's Blender 3.4.1 BVH importer opens files with mode 'rU', which Python 3.11 refuses:
# drop the U.
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "") or "r"
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_u

args = sys.argv[sys.argv.index("--") + 1:]
if len(args) < 2 or len(args) % 2:
    sys.exit("usage: -- IN.bvh OUT.fbx [IN.bvh OUT.fbx ...]")
for src, dst in zip(args[0::2], args[1::2]):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=src, update_scene_fps=True, update_scene_duration=True,
                            frame_start=1, global_scale=1.0, rotate_mode='NATIVE')
    # The importer sets frame_end one past the last key: export exactly the BVH's frames.
    scene = bpy.context.scene
    action = bpy.context.object.animation_data.action
    scene.frame_start, scene.frame_end = (int(round(f)) for f in action.frame_range)
    bpy.ops.export_scene.fbx(filepath=dst, object_types={'ARMATURE'}, add_leaf_bones=True,
                             bake_anim=True, bake_anim_use_all_bones=True,
                             bake_anim_use_nla_strips=False, bake_anim_use_all_actions=False,
                             bake_anim_force_startend_keying=True, bake_anim_step=1.0,
                             bake_anim_simplify_factor=0.0, axis_forward='-Z', axis_up='Y',
                             apply_unit_scale=True, apply_scale_options='FBX_SCALE_NONE',
                             global_scale=1.0)
    print("bvh_to_fbx_blender: wrote", dst)
