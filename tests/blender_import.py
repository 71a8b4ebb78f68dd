# Run by Blender: blender -b --factory-startup --python blender_import.py -- FILE JOINTS FRAMES ...
# Imports each BVH with Blender's own importer and checks its bone and frame counts; exits 1 on
# any difference (Blender itself exits 0 after a script's exception unless told otherwise).
import builtins
import sys

import bpy

# Debian's Blender 3.4 importer opens files in mode "rU", which Python 3.11 no longer accepts;
# the mode without "U" is what that importer means.
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)


builtins.open = _open_without_u

args = sys.argv[sys.argv.index("--") + 1:]
failed = False
for path, joints, frames in zip(args[0::3], args[1::3], args[2::3]):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        bpy.ops.import_anim.bvh(filepath=path)
    except Exception as e:  # the importer's own error, e.g. a malformed file
        print(f"FAIL {path}: Blender's importer refused it: {e}")
        failed = True
        continue
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    first, last = armature.animation_data.action.frame_range
    got = (len(armature.data.bones), int(last - first) + 1)
    if got != (int(joints), int(frames)):
        print(f"FAIL {path}: Blender imported {got[0]} bones and {got[1]} frames, expected {joints} and {frames}")
        failed = True
    else:
        print(f"imported {path}: {got[0]} bones, {got[1]} frames")
sys.exit(1 if failed else 0)
