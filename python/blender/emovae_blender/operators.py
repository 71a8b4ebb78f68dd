# Apply emotion: the active armature's action through an emovae model into a new action
# `<action>.<emotion>`, the original kept (and undoable). Every refusal is a Blender report that
# names the problem, and nothing is changed before the generated motion is in hand.
import os
import time

import bpy

from . import armature_motion

_models = {}  # (path, its mtime, backend) -> the loaded emovae.Model


def emovae_package():
    from . import emovae  # the package the zip carries
    return emovae


def load_model(path, backend="auto"):
    key = (path, os.path.getmtime(path), backend)
    if key not in _models:
        _models.clear()  # one model at a time: a new file or backend replaces it
        _models[key] = emovae_package().load_model(path, backend=backend)
    return _models[key]


class Refused(Exception):
    """A problem of the user's input, reported as it is."""


def _armature(context):
    obj = context.active_object
    if obj is None:
        raise Refused("no active object: select an armature")
    if obj.type != "ARMATURE":
        raise Refused(f"the active object '{obj.name}' is a {obj.type.lower()}, not an armature: select an armature")
    if obj.animation_data is None or obj.animation_data.action is None:
        raise Refused(f"the armature '{obj.name}' has no action to give an emotion: animate it or import a BVH "
                      "(File > Import > BVH (emovae))")
    return obj


def _label(emotion):
    """What the new action is called after: the emotion, or a track's emotions in order."""
    if not any(c in emotion for c in ",@*"):
        return emotion.strip()
    names = []
    for key in emotion.split(","):
        name = key.split("@")[0].split("*")[0].strip()
        if name and (not names or names[-1] != name):
            names.append(name)
    return "-".join(names)


class EMOVAE_OT_apply_emotion(bpy.types.Operator):
    """Give the active armature's action an emotion: a new action <action>.<emotion>, the original kept"""
    bl_idname = "emovae.apply_emotion"
    bl_label = "Apply emotion"
    bl_options = {"REGISTER", "UNDO"}

    model: bpy.props.StringProperty(name="Model", subtype="FILE_PATH", description="an emovae checkpoint (emovae train)")
    emotion: bpy.props.StringProperty(
        name="Emotion", description='one of the model\'s styles ("sad"), or emotions along the clip at seconds from '
        'the first frame: "normal@0,sad@1.5,happy*0.5@4" (an intensity *g per key)')
    gain: bpy.props.FloatProperty(name="Intensity", default=-1.0, min=-1.0, max=100.0,
                                  description="the change added this many times, 0 to 10; -1: the model's own")
    alpha: bpy.props.FloatProperty(name="Alpha", default=0.3, min=0.0, max=1.0, description="AdaIN blend")
    frame_start: bpy.props.IntProperty(name="Start", default=-1, description="first frame; -1: the action's first")
    frame_end: bpy.props.IntProperty(name="End", default=-1, description="last frame; -1: the action's last")
    backend: bpy.props.EnumProperty(name="Backend", items=[
        ("auto", "Auto", "Vulkan on a GPU, else the CPU"),
        ("cpu", "CPU", "Eigen on the CPU's cores"),
        ("vulkan", "Vulkan", "the first Vulkan device: a GPU of any vendor, or Mesa's CPU driver")], default="auto")
    joint_map: bpy.props.StringProperty(name="Joint map", subtype="FILE_PATH", default="",
                                        description="a JSON joint map for a rig emovae does not know (optional)")
    foot_contact: bpy.props.BoolProperty(name="Keep feet planted", default=True,
                                         description="hold each foot where the original plants it")

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 100)
        exported = armature_motion.temporary_bvh()
        try:
            return self._apply(context, wm, exported)
        except Refused as e:
            self.report({"ERROR"}, str(e))
        except Exception as e:  # emovae's own errors name the file, field or key; here, in the panel's words
            armature = context.active_object.name if context.active_object else ""
            text = str(e).replace("the content Motion", f"the armature '{armature}'").replace("--joint-map", "the joint map")
            self.report({"ERROR"}, f"emovae: {text}")
        finally:
            wm.progress_end()
            os.remove(exported)
            if context.workspace:
                context.workspace.status_text_set(None)
        return {"CANCELLED"}

    def _status(self, context, wm, text, fraction):
        wm.progress_update(int(100 * fraction))
        if context.workspace:
            context.workspace.status_text_set(f"emovae: {text}")

    def _apply(self, context, wm, exported):
        armature = _armature(context)
        assigned = action = armature.animation_data.action
        # An action this made is applied again from the motion it was made of, not on top of itself.
        source = action.get("emovae_source")
        if isinstance(source, str) and source in bpy.data.actions:
            action = bpy.data.actions[source]
        path = bpy.path.abspath(self.model)
        if not self.model:
            raise Refused("no model: give an emovae checkpoint (model=...)")
        if not os.path.isfile(path):
            raise Refused(f"{path}: no such file (an emovae checkpoint is expected)")
        if not self.emotion.strip():
            raise Refused("no emotion: give one of the model's styles, or keys along the clip")
        if self.gain != -1.0 and not 0.0 <= self.gain <= 10.0:
            raise Refused(f"intensity {self.gain:g} is outside 0 to 10 (-1: the model's own)")
        joint_map = bpy.path.abspath(self.joint_map) if self.joint_map else None
        if joint_map and not os.path.isfile(joint_map):
            raise Refused(f"{joint_map}: no such file (a JSON joint map is expected)")
        first = self.frame_start if self.frame_start >= 0 else int(round(action.frame_range[0]))
        last = self.frame_end if self.frame_end >= 0 else int(round(action.frame_range[1]))
        if last < first:
            raise Refused(f"the frame range {first}-{last} is empty")
        start = time.perf_counter()
        self._status(context, wm, "loading the model", 0.05)
        model = load_model(path, self.backend)
        self._status(context, wm, f"reading {armature.name}'s frames {first}-{last}", 0.15)
        armature.animation_data.action = action
        try:
            armature_motion.export_bvh(context, armature, first, last, exported)
        finally:
            armature.animation_data.action = assigned
        emovae = emovae_package()
        content = emovae.read_bvh(exported)
        self._status(context, wm, f"generating on {model.backend}", 0.3)
        generated = model.generate(content, emotion=self.emotion.strip(), alpha=self.alpha,
                                   gain=None if self.gain == -1.0 else self.gain, joint_map=joint_map,
                                   foot_contact=self.foot_contact)
        self._status(context, wm, "writing the action", 0.7)
        new = armature_motion.write_action(armature, generated, f"{action.name}.{_label(self.emotion)}", first,
                                           lambda done: self._status(context, wm, "writing the action", 0.7 + 0.3 * done))
        new["emovae_source"] = action.name
        action.use_fake_user = True  # the original stays in the file, unassigned
        armature.animation_data.action = new
        self.report({"INFO"}, f"emovae: action '{new.name}' ({content.frame_count} frames, {self.emotion.strip()}) "
                              f"in {time.perf_counter() - start:.1f} s on {model.backend}; the original '{action.name}' is kept")
        return {"FINISHED"}


def register():
    bpy.utils.register_class(EMOVAE_OT_apply_emotion)


def unregister():
    bpy.utils.unregister_class(EMOVAE_OT_apply_emotion)
