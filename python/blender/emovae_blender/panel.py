# The sidebar panel (3D Viewport > Sidebar > emovae) for the active armature: the model file, an
# emotion of its styles or a track of emotions keyed at frames, the intensity, the frame range
# and the backend; its button runs emovae.apply_emotion with them.
import os

import bpy

from . import operators

_style_items = {}  # (path, mtime) -> enum items of the model's styles (kept: Blender reads their strings later)


def style_items(self, context):
    settings = context.scene.emovae
    path = bpy.path.abspath(settings.model)
    try:
        key = (path, os.path.getmtime(path))
        if key not in _style_items:
            styles = operators.load_model(path, "cpu").styles
            _style_items[key] = [(s, s, f"the model's style '{s}'" + (" (the content as it is)" if i == 0 else ""))
                                 for i, s in enumerate(styles)]
        return _style_items[key]
    except Exception:  # no model yet, or not one: nothing to choose
        return [("", "(choose a model)", "")]


class EmovaeKey(bpy.types.PropertyGroup):
    frame: bpy.props.IntProperty(name="Frame", description="where this emotion holds")
    emotion: bpy.props.EnumProperty(name="Emotion", items=style_items)
    intensity: bpy.props.FloatProperty(name="Intensity", default=-1.0, min=-1.0, max=10.0,
                                       description="the change added this many times at this key; -1: the panel's")


class EmovaeSettings(bpy.types.PropertyGroup):
    model: bpy.props.StringProperty(name="Model", subtype="FILE_PATH", description="an emovae checkpoint (emovae train)")
    emotion: bpy.props.EnumProperty(name="Emotion", items=style_items)
    use_track: bpy.props.BoolProperty(name="Along the clip", description="emotions keyed at frames, linear between keys")
    keys: bpy.props.CollectionProperty(type=EmovaeKey)
    key_index: bpy.props.IntProperty()
    gain: bpy.props.FloatProperty(name="Intensity", default=-1.0, min=-1.0, max=10.0,
                                  description="the change added this many times; -1: the model's own")
    use_range: bpy.props.BoolProperty(name="Frame range", description="a range of the action; off: all of it")
    frame_start: bpy.props.IntProperty(name="Start", default=1, min=0)
    frame_end: bpy.props.IntProperty(name="End", default=250, min=0)
    backend: bpy.props.EnumProperty(name="Backend", items=[
        ("auto", "Auto", "Vulkan on a GPU, else the CPU"), ("cpu", "CPU", "Eigen on the CPU's cores"),
        ("vulkan", "Vulkan", "the first Vulkan device")], default="auto")


def track_text(settings, first, fps):
    """The panel's keys as emovae's track: seconds from the first frame."""
    keys = sorted(settings.keys, key=lambda k: k.frame)
    return ",".join(f"{k.emotion}{'' if k.intensity < 0 else f'*{k.intensity:g}'}@{max(0, k.frame - first) / fps:.6g}"
                    for k in keys)


class EMOVAE_OT_add_key(bpy.types.Operator):
    """Key the chosen emotion at the current frame"""
    bl_idname = "emovae.add_key"
    bl_label = "Add key"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.scene.emovae
        key = settings.keys.add()
        key.frame = context.scene.frame_current
        if settings.emotion:
            key.emotion = settings.emotion
        settings.key_index = len(settings.keys) - 1
        return {"FINISHED"}


class EMOVAE_OT_remove_key(bpy.types.Operator):
    """Remove the selected key"""
    bl_idname = "emovae.remove_key"
    bl_label = "Remove key"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.scene.emovae
        if 0 <= settings.key_index < len(settings.keys):
            settings.keys.remove(settings.key_index)
            settings.key_index = min(settings.key_index, len(settings.keys) - 1)
        return {"FINISHED"}


class EMOVAE_UL_keys(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.split(factor=0.3, align=True)
        row.prop(item, "frame", text="", emboss=False)
        row = row.split(factor=0.6, align=True)
        row.prop(item, "emotion", text="")
        row.prop(item, "intensity", text="")


class EMOVAE_PT_panel(bpy.types.Panel):
    bl_label = "emovae"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "emovae"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split, layout.use_property_decorate = True, False
        settings = context.scene.emovae
        obj = context.active_object
        if obj is None or obj.type != "ARMATURE":
            layout.label(text="Select an armature", icon="INFO")
        else:
            action = obj.animation_data.action if obj.animation_data else None
            layout.label(text=f"{obj.name}: {action.name if action else 'no action'}", icon="ARMATURE_DATA")
        layout.prop(settings, "model")
        layout.prop(settings, "use_track")
        if settings.use_track:
            row = layout.row()
            row.template_list("EMOVAE_UL_keys", "", settings, "keys", settings, "key_index", rows=3)
            column = row.column(align=True)
            column.operator(EMOVAE_OT_add_key.bl_idname, icon="ADD", text="")
            column.operator(EMOVAE_OT_remove_key.bl_idname, icon="REMOVE", text="")
        layout.prop(settings, "emotion")
        layout.prop(settings, "gain")
        layout.prop(settings, "use_range")
        if settings.use_range:
            row = layout.row(align=True)
            row.prop(settings, "frame_start")
            row.prop(settings, "frame_end")
        layout.prop(settings, "backend")
        button = layout.row()
        button.scale_y = 1.4
        apply = button.operator(operators.EMOVAE_OT_apply_emotion.bl_idname, icon="PLAY")
        apply.model, apply.gain, apply.backend = settings.model, settings.gain, settings.backend
        first = 0  # the frame the track's seconds count from: the first frame applied
        if settings.use_range:
            apply.frame_start, apply.frame_end = settings.frame_start, settings.frame_end
            first = settings.frame_start
        elif obj is not None and obj.animation_data and obj.animation_data.action:
            first = int(round(obj.animation_data.action.frame_range[0]))
        fps = context.scene.render.fps / context.scene.render.fps_base
        apply.emotion = track_text(settings, first, fps) if settings.use_track and settings.keys else settings.emotion


classes = (EmovaeKey, EmovaeSettings, EMOVAE_OT_add_key, EMOVAE_OT_remove_key, EMOVAE_UL_keys, EMOVAE_PT_panel)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.emovae = bpy.props.PointerProperty(type=EmovaeSettings)


def unregister():
    del bpy.types.Scene.emovae
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
