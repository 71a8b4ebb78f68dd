# File > Import > BVH (emovae): Blender's own BVH importer, made to work on Debian 12's Blender
# 3.4, whose importer opens files in mode "rU" that its Python 3.11 refuses. The mode without
# "U" is what the importer means; only the importer's module sees the change, for the call.
import builtins
import contextlib

import bpy
from bpy_extras.io_utils import ImportHelper


@contextlib.contextmanager
def readable_by_blenders_importer():
    from io_anim_bvh import import_bvh
    had_own = "open" in vars(import_bvh)
    own = vars(import_bvh).get("open")
    import_bvh.open = lambda file, mode="r", *args, **kwargs: builtins.open(file, mode.replace("U", ""), *args, **kwargs)
    try:
        yield
    finally:
        if had_own:
            import_bvh.open = own
        else:
            del import_bvh.open


class EMOVAE_OT_import_bvh(bpy.types.Operator, ImportHelper):
    """Import a BVH file as an armature with its action (Blender's importer, at the file's frame rate)"""
    bl_idname = "emovae.import_bvh"
    bl_label = "Import BVH (emovae)"
    bl_options = {"REGISTER", "UNDO"}
    filename_ext = ".bvh"
    filter_glob: bpy.props.StringProperty(default="*.bvh", options={"HIDDEN"})

    def execute(self, context):
        import os
        if not os.path.isfile(self.filepath):
            self.report({"ERROR"}, f"{self.filepath}: no such file (a BVH file is expected)")
            return {"CANCELLED"}
        with readable_by_blenders_importer():
            try:
                # The scene takes the file's frame rate and length, so that a frame is a frame of the file.
                return bpy.ops.import_anim.bvh(filepath=self.filepath, update_scene_fps=True, update_scene_duration=True)
            except Exception as e:  # the importer's own refusal of a malformed file, as a report
                self.report({"ERROR"}, f"{self.filepath}: Blender's BVH importer refused it: {e}")
                return {"CANCELLED"}


def menu_entry(self, context):
    self.layout.operator(EMOVAE_OT_import_bvh.bl_idname, text="BVH (emovae) (.bvh)")


def register():
    bpy.utils.register_class(EMOVAE_OT_import_bvh)
    bpy.types.TOPBAR_MT_file_import.append(menu_entry)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_entry)
    bpy.utils.unregister_class(EMOVAE_OT_import_bvh)
