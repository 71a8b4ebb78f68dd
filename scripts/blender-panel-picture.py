# Draws docs/figures/blender_panel.png: Blender's window with the emovae panel beside the Mixamo
# capture given normal, then sad, then happy (a track of three keys), under Xvfb
# (scripts/blender-panel-picture.sh runs it). Blender 3.4 has no API to choose a sidebar tab,
# so for the picture the panel is registered again in the sidebar's
# first tab ("Item"), the one a fresh window opens on, below that tab's Transform panel;
# otherwise it is the add-on's own panel.
import sys

import bpy

zip_path, model, clip, out = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.preferences.addon_install(filepath=zip_path)
bpy.ops.preferences.addon_enable(module="emovae_blender")
from emovae_blender import panel  # noqa: E402

for name in ("Cube", "Light", "Camera"):
    if name in bpy.data.objects:
        bpy.data.objects.remove(bpy.data.objects[name])
bpy.ops.emovae.import_bvh(filepath=clip)
armature = bpy.context.active_object
armature.select_set(True)
bpy.context.scene.frame_end = int(armature.animation_data.action.frame_range[1])
settings = bpy.context.scene.emovae
settings.model = model
settings.emotion = "sad"
settings.use_track = True
for frame, emotion in ((1, "normal"), (30, "sad"), (60, "happy")):
    key = settings.keys.add()
    key.frame, key.emotion = frame, emotion
settings.keys[2].intensity = 0.5
bpy.ops.emovae.apply_emotion(model=model, emotion="normal@0,sad@1,happy*0.5@2", backend="cpu")
bpy.context.scene.frame_set(45)
bpy.utils.unregister_class(panel.EMOVAE_PT_panel)
panel.EMOVAE_PT_panel.bl_category = "Item"

bpy.utils.register_class(panel.EMOVAE_PT_panel)


def picture():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                space = area.spaces.active
                space.show_region_ui = True
                space.overlay.show_floor = True
                region = next(r for r in area.regions if r.type == "WINDOW")
                with bpy.context.temp_override(window=window, area=area, region=region):
                    bpy.ops.view3d.view_selected()
    return None


def shoot():
    bpy.ops.screen.screenshot(filepath=out)
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(picture, first_interval=1.0)
bpy.app.timers.register(shoot, first_interval=4.0)
