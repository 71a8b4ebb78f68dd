# emovae in Blender: give the active armature's action an emotion, or one that changes along
# the clip, from a model file, on the armature's own bones (any humanoid rig emovae's joint map
# knows, or a map file names). The zip that CMake builds (build/blender/emovae_blender.zip)
# carries the emovae package beside this add-on, so installing the zip is all there is to do.
bl_info = {
    "name": "emovae",
    "author": "emovae",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > emovae; File > Import > BVH (emovae)",
    "description": "Give an armature's motion an emotion (a style-transfer VAE, on the CPU or any Vulkan GPU)",
    "category": "Animation",
}

from . import bvh_import, operators, panel  # noqa: E402  (after bl_info, as Blender reads it)

_modules = (bvh_import, operators, panel)


def register():
    for module in _modules:
        module.register()


def unregister():
    for module in reversed(_modules):
        module.unregister()
