# Run by Blender (tests/blender_addon_test.sh): blender -b --python blender_addon_test.py -- CHECK ZIP MODEL CLIP DIR EMOVAE
# Each CHECK is a CTest test of its own: install (the zip installs and enables from a clean user
# folder), apply (the Mixamo capture imported, given "sad": a new action that Blender's exporter
# writes as emovae generate does, the original untouched), refusals (each bad input reported by
# name, nothing changed). Exits 1 on any failure (Blender exits 0 after a script's exception).
import math
import os
import subprocess
import sys
import traceback

import bpy

check, zip_path, model, clip, work, emovae_binary = sys.argv[sys.argv.index("--") + 1:]


def install():
    bpy.ops.preferences.addon_install(filepath=zip_path)
    bpy.ops.preferences.addon_enable(module="emovae_blender")
    import emovae_blender
    where = os.path.realpath(emovae_blender.__file__)
    assert where.startswith(os.path.realpath(os.environ["BLENDER_USER_SCRIPTS"])), f"installed at {where}"
    assert hasattr(bpy.ops.emovae, "apply_emotion") and hasattr(bpy.ops.emovae, "import_bvh")
    return emovae_blender


def read_channels(path):
    """A BVH file's channel names and its frames (rows of floats)."""
    lines = open(path).read().splitlines()
    names, start = [], lines.index("MOTION")
    for line in lines[:start]:
        words = line.split()
        if words and words[0] == "CHANNELS":
            names += words[2:]
    return names, [[float(x) for x in line.split()] for line in lines[start + 3:] if line.strip()]


def export(obj, path):
    """The armature's action, its frames, through Blender's own BVH exporter."""
    bpy.context.view_layer.objects.active = obj
    first, last = (int(round(f)) for f in obj.animation_data.action.frame_range)
    assert bpy.ops.export_anim.bvh(filepath=path, frame_start=first, frame_end=last) == {"FINISHED"}


def import_mixamo():
    before = set(bpy.data.objects)
    assert bpy.ops.emovae.import_bvh(filepath=clip) == {"FINISHED"}
    (armature,) = [o for o in bpy.data.objects if o not in before and o.type == "ARMATURE"]
    bpy.context.view_layer.objects.active = armature
    return armature


def keys_of(action):
    return {(c.data_path, c.array_index): [tuple(k.co) for k in c.keyframe_points] for c in action.fcurves}


def check_install():
    install()
    # Blender's "Install from file" put it in the user folder; a later session finds it enabled
    # once the preferences are saved, as a user would (the shell script starts that session).
    bpy.ops.wm.save_userpref()
    print("installed and enabled from", zip_path)


def check_apply():
    install()
    armature = import_mixamo()
    original = armature.animation_data.action
    assert len(armature.data.bones) == 55, len(armature.data.bones)
    before = keys_of(original)
    export(armature, os.path.join(work, "original.bvh"))
    generated = os.path.join(work, "cli.bvh")
    cli = subprocess.run([emovae_binary, "generate", "--model", model, "--content", os.path.join(work, "original.bvh"),
                          "--emotion", "sad", "--backend", "cpu", "--out", generated], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    assert bpy.ops.emovae.apply_emotion(model=model, emotion="sad", backend="cpu") == {"FINISHED"}
    new = armature.animation_data.action
    assert new.name == f"{original.name}.sad", new.name
    assert original.name in bpy.data.actions and original.use_fake_user, "the original action is not kept"
    assert keys_of(original) == before, "the original action changed"
    export(armature, os.path.join(work, "applied.bvh"))
    names, ours = read_channels(os.path.join(work, "applied.bvh"))
    cli_names, theirs = read_channels(generated)
    assert names == cli_names and len(ours) == len(theirs) == 69, (len(ours), len(theirs))
    worst = {"rotation": 0.0, "position": 0.0}
    for a, b in zip(ours, theirs):
        for name, x, y in zip(names, a, b):
            kind = "rotation" if name.endswith("rotation") else "position"
            gap = abs(math.remainder(x - y, 360.0)) if kind == "rotation" else abs(x - y)
            worst[kind] = max(worst[kind], gap)
    print(f"exported action against emovae generate: largest rotation gap {worst['rotation']:.5f} deg, "
          f"position gap {worst['position']:.5f}")
    assert worst["rotation"] <= 0.05 and worst["position"] <= 0.05, worst
    # The changed clip is not the original (it was given an emotion).
    _, plain = read_channels(os.path.join(work, "original.bvh"))
    assert max(abs(math.remainder(x - y, 360.0)) for a, b in zip(plain, ours) for x, y in zip(a, b)) > 1.0
    # Applied again (an emotion along the clip, as keys): from the original motion, not on top
    # of the sad one, into a new action of its own.
    assert bpy.ops.emovae.apply_emotion(model=model, emotion="normal@0,sad@1.5", backend="cpu") == {"FINISHED"}
    along = armature.animation_data.action
    assert along.name == f"{original.name}.normal-sad", along.name
    assert keys_of(original) == before and new.name in bpy.data.actions
    export(armature, os.path.join(work, "along.bvh"))
    _, frames = read_channels(os.path.join(work, "along.bvh"))
    first_gap = max(abs(math.remainder(x - y, 360.0)) for name, x, y in zip(names, frames[0], plain[0]) if name.endswith("rotation"))
    last_gap = max(abs(math.remainder(x - y, 360.0)) for name, x, y in zip(names, frames[-1], ours[-1]) if name.endswith("rotation"))
    print(f"normal@0,sad@1.5: first frame {first_gap:.3f} deg from the original, last {last_gap:.3f} deg from sad's")
    assert last_gap <= 0.5, last_gap


def refused(words, **kwargs):
    """apply_emotion refuses with a report naming `words`, and changes no action."""
    actions = {a.name: keys_of(a) for a in bpy.data.actions}
    active = bpy.context.view_layer.objects.active
    assigned = active.animation_data.action if active and active.animation_data else None
    try:
        bpy.ops.emovae.apply_emotion(**{"model": model, "emotion": "sad", "backend": "cpu", **kwargs})
    except RuntimeError as e:  # how a headless operator's error report arrives
        assert words in str(e), f"expected {words!r} in {e}"
        assert "Traceback" not in str(e), str(e)
    else:
        raise AssertionError(f"no error, expected {words!r}")
    assert {a.name: keys_of(a) for a in bpy.data.actions} == actions, f"{words}: an action changed"
    if active and active.animation_data:
        assert active.animation_data.action == assigned, f"{words}: another action assigned"
    print("refused:", words)


def check_refusals():
    install()
    armature = import_mixamo()
    refused("no such file (an emovae checkpoint is expected)", model=os.path.join(work, "missing.safetensors"))
    damaged = os.path.join(work, "damaged.safetensors")
    with open(damaged, "wb") as f:
        f.write(b"\x10\x00\x00\x00\x00\x00\x00\x00not a checkpoint")
    refused(f"emovae: {damaged}", model=damaged)
    refused("unknown style 'joyful'", emotion="joyful")
    refused("keys go in time order", emotion="sad@2,happy@1")
    refused("intensity 12 is outside 0 to 10", gain=12.0)
    # A mesh selected.
    bpy.ops.mesh.primitive_cube_add()
    refused("is a mesh, not an armature: select an armature")
    # An armature without an action.
    still = bpy.data.objects.new("Still", bpy.data.armatures.new("Still"))
    bpy.context.collection.objects.link(still)
    bpy.context.view_layer.objects.active = still
    refused("the armature 'Still' has no action to give an emotion")
    # A rig no joint map knows: three bones named a, b, c, animated.
    bpy.context.view_layer.objects.active = None
    data = bpy.data.armatures.new("Odd")
    odd = bpy.data.objects.new("Odd", data)
    bpy.context.collection.objects.link(odd)
    bpy.context.view_layer.objects.active = odd
    bpy.ops.object.mode_set(mode="EDIT")
    parent = None
    for i, name in enumerate("abc"):
        bone = data.edit_bones.new(name)
        bone.head, bone.tail, bone.parent = (0, 0, i), (0, 0, i + 1), parent
        parent = bone
    bpy.ops.object.mode_set(mode="OBJECT")
    for frame in (1, 10):
        odd.pose.bones["b"].rotation_quaternion = (1, 0.1 * frame, 0, 0)
        odd.pose.bones["b"].keyframe_insert("rotation_quaternion", frame=frame)
    refused("emovae: the armature 'Odd': could not guess which joint is the head from the joint names (a, b, c): "
            "give a map with the joint map")
    assert armature.animation_data.action.name.endswith("mixamo_freebvh")


try:
    {"install": check_install, "apply": check_apply, "refusals": check_refusals}[check]()
    print("PASS", check)
except Exception:
    traceback.print_exc()
    print("FAIL", check)
    sys.exit(1)
