#!/bin/sh
# docs/figures/blender_panel.png: the add-on's panel in Blender under Xvfb (apt-get install xvfb),
# with a model (e.g. study/model_seed1.safetensors) and the Mixamo capture of ../shared.
# Usage: scripts/blender-panel-picture.sh MODEL [OUT]
set -e
here=$(cd "$(dirname "$0")/.." && pwd)
model=$(realpath "$1")
out=$(realpath -m "${2:-$here/docs/figures/blender_panel.png}")
user=$(mktemp -d)
trap 'rm -rf "$user"' EXIT
export BLENDER_USER_CONFIG="$user/config" BLENDER_USER_SCRIPTS="$user/scripts"
# A file to open: Blender shows no splash screen over it.
blender -b --factory-startup --python-expr "import bpy; bpy.ops.wm.save_as_mainfile(filepath='$user/start.blend')" >/dev/null
xvfb-run -a -s "-screen 0 1600x900x24" blender "$user/start.blend" --python "$here/scripts/blender-panel-picture.py" -- \
  "$here/build/blender/emovae_blender.zip" "$model" "$here/../shared/datasets/other-skeletons/mixamo_freebvh.bvh" "$out"
echo "$out"
