#!/bin/sh
# The Blender add-on (build/blender/emovae_blender.zip) in headless Blender, one check per CTest
# test (tests/blender_addon_test.py says which): from a clean user folder (its own config and
# scripts folders: no factory settings needed), with a model trained
# for one epoch. Skips where Blender is not installed (CI installs it and requires this check).
emovae="$1"
zip="$2"
captures="$3"
check="$4"
. "$(dirname "$0")/with_data_set.sh"
[ -f "$captures/mixamo_freebvh.bvh" ] || { echo "no captures of other skeletons at $captures: skipped"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
if ! command -v blender >/dev/null 2>&1; then
  [ -n "${EMOVAE_REQUIRE_BLENDER:-}" ] && fail "EMOVAE_REQUIRE_BLENDER is set and Blender is not installed"
  echo "Blender is not installed: skipped"
  exit 77
fi
[ -f "$zip" ] || fail "no add-on at $zip (the build writes it)"
export BLENDER_USER_CONFIG="$dir/config" BLENDER_USER_SCRIPTS="$dir/scripts"
"$emovae" train --backend cpu --epochs 1 --out "$dir/m.safetensors" >"$dir/train.txt" 2>&1 || { cat "$dir/train.txt"; fail "training"; }
blender -b --python "$(dirname "$0")/blender_addon_test.py" -- \
  "$check" "$zip" "$dir/m.safetensors" "$captures/mixamo_freebvh.bvh" "$dir" "$emovae" >"$dir/blender.txt" 2>&1
grep -q "^PASS $check" "$dir/blender.txt" || { cat "$dir/blender.txt"; fail "$check"; }
grep -E "^(installed|exported|refused|normal@0)" "$dir/blender.txt"
if [ "$check" = install ]; then
  # A later Blender session with those preferences has it enabled: the one-line headless call works.
  blender -b --python-expr "import bpy; bpy.ops.emovae.import_bvh(filepath='$captures/mixamo_freebvh.bvh'); \
print('APPLIED', bpy.ops.emovae.apply_emotion(model='$dir/m.safetensors', emotion='sad', backend='cpu'), \
bpy.context.active_object.animation_data.action.name)" >"$dir/again.txt" 2>&1
  grep -q "APPLIED {'FINISHED'} mixamo_freebvh.sad" "$dir/again.txt" || { cat "$dir/again.txt"; fail "a later session: apply_emotion"; }
  echo "a later session: bpy.ops.emovae.apply_emotion(...) -> $(grep APPLIED "$dir/again.txt")"
fi
