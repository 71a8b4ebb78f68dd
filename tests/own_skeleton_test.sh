#!/bin/sh
# A user's own captures (Mixamo, mocapbank) through the command line, and what a new user tries:
# two trainings into one file, --lr nan, --threads 100000, /dev/null as a clip, a damaged
# checkpoint in a study folder (and --retrain), a joint map that leaves a limb out; a batch plan
# of clips on three skeletons.
emovae="$1"
captures="$2"
. "$(dirname "$0")/with_data_set.sh"
[ -f "$captures/mixamo_freebvh.bvh" ] || { echo "no captures of other skeletons at $captures: skipped"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
sad="$EMOVAE_DATA/data/dataset-1_walk_sad_001.bvh"

# Two trainings into one checkpoint: the second is refused while the first holds it.
"$emovae" train --backend cpu --epochs 2 --out "$dir/m.safetensors" >"$dir/first.txt" 2>&1 &
first=$!
for i in $(seq 1 200); do [ -f "$dir/m.safetensors.lock" ] && break; sleep 0.05; done
"$emovae" train --backend cpu --epochs 2 --out "$dir/m.safetensors" >"$dir/second.txt" 2>&1 &&
  fail "a second training into the same file was let through"
grep -q "m.safetensors: another process (pid $first) is training into it" "$dir/second.txt" ||
  { cat "$dir/second.txt"; fail "the refusal does not name the file and the process"; }
wait $first || { cat "$dir/first.txt"; fail "the first training failed"; }
[ -f "$dir/m.safetensors.lock" ] && fail "the lock file was left behind"

# Range checks before any loading; NaN is out of every range.
"$emovae" train --lr nan --out "$dir/x.safetensors" >"$dir/lr.txt" 2>&1 && fail "--lr nan was taken"
grep -q "the learning rate (--lr, learning_rate) must lie in (0, 1\], got nan" "$dir/lr.txt" || { cat "$dir/lr.txt"; fail "--lr nan"; }
[ -f "$dir/x.safetensors" ] && fail "--lr nan wrote a checkpoint"

# The Mixamo capture made sad, on its own skeleton, the joint map printed.
"$emovae" generate --model "$dir/m.safetensors" --content "$captures/mixamo_freebvh.bvh" --style "$sad" \
  --out "$dir/sad.bvh" --threads 100000 >"$dir/gen.txt" 2>&1 || { cat "$dir/gen.txt"; fail "generate on Mixamo"; }
grep -q "joint map (Mixamo, built in)" "$dir/gen.txt" || { cat "$dir/gen.txt"; fail "the joint map is not printed"; }
grep -q "UpperArm_L <- mixamorig:LeftArm" "$dir/gen.txt" || fail "the map's lines"
grep -q -- "--threads 100000 is more than this machine's" "$dir/gen.txt" || { cat "$dir/gen.txt"; fail "--threads not bounded"; }
[ "$(grep -c -E '^\s*(ROOT|JOINT) ' "$dir/sad.bvh")" -eq 55 ] || fail "not 55 joints"
grep -q "^Frames: 69" "$dir/sad.bvh" || fail "not 69 frames"
grep -q "JOINT mixamorig:LeftHandThumb1" "$dir/sad.bvh" || fail "the fingers are gone"
# The same joint names and channel orders as the content's.
sed -n '/^MOTION/q;p' "$dir/sad.bvh" | grep -E 'ROOT|JOINT|CHANNELS' | tr -s ' \t' ' ' | sed 's/^ //' >"$dir/sad.bvh.names"
sed -n '/^MOTION/q;p' "$captures/mixamo_freebvh.bvh" | grep -E 'ROOT|JOINT|CHANNELS' | tr -s ' \t' ' ' | sed 's/^ //' >"$dir/content.names"
cmp -s "$dir/content.names" "$dir/sad.bvh.names" || fail "other joint names or channel orders than the content's"
"$emovae" render --overlay --bvh "$captures/mixamo_freebvh.bvh" --bvh "$dir/sad.bvh" --out "$dir/sad.png" >/dev/null 2>&1 ||
  fail "render --overlay on Mixamo"
"$emovae" view --overlay --bvh "$captures/mixamo_freebvh.bvh" --bvh "$dir/sad.bvh" --out "$dir/sad.html" >/dev/null 2>&1 ||
  fail "view --overlay on Mixamo"
# mocapbank: 19 joints, no toes; and a Mixamo clip as the style.
"$emovae" generate --model "$dir/m.safetensors" --content "$captures/mocapbank.bvh" --style "$captures/mixamo_freebvh.bvh" \
  --emotion sad --out "$dir/raised.bvh" >"$dir/gen2.txt" 2>&1 || { cat "$dir/gen2.txt"; fail "generate on mocapbank"; }
grep -q "Toes_L <- (none" "$dir/gen2.txt" || { cat "$dir/gen2.txt"; fail "mocapbank's missing toes are not said"; }
[ "$(grep -c -E '^\s*(ROOT|JOINT) ' "$dir/raised.bvh")" -eq 19 ] || fail "not 19 joints"
grep -q "^Frames: 455" "$dir/raised.bvh" || fail "not 455 frames"

# Blender's own importer takes both (CI installs Blender and requires this check; elsewhere it
# runs where Blender is installed).
if command -v blender >/dev/null 2>&1; then
  blender -b --factory-startup --python "$(dirname "$0")/blender_import.py" -- \
    "$dir/sad.bvh" 55 69 "$dir/raised.bvh" 19 455 >"$dir/blender.txt" 2>&1 || { cat "$dir/blender.txt"; fail "Blender's import"; }
  grep "^imported" "$dir/blender.txt"
elif [ -n "${EMOVAE_REQUIRE_BLENDER:-}" ]; then
  fail "EMOVAE_REQUIRE_BLENDER is set and Blender is not installed"
else
  echo "Blender is not installed: the import into Blender is not checked here (.ci/run checks it)"
fi

# A batch plan with clips of three skeletons: each comes back on its own.
printf 'content,style,emotion,out\n%s,%s,,mixamo_sad.bvh\n%s,%s,happy,mocapbank_happy.bvh\n%s,%s,,walk_sad.bvh\n' \
  "$captures/mixamo_freebvh.bvh" "$sad" "$captures/mocapbank.bvh" "$captures/mixamo_freebvh.bvh" "$sad" "$sad" >"$dir/plan.csv"
"$emovae" generate --model "$dir/m.safetensors" --batch-plan "$dir/plan.csv" --out-dir "$dir/batch" >"$dir/batch.txt" 2>&1 ||
  { cat "$dir/batch.txt"; fail "a batch plan of other skeletons"; }
[ "$(grep -c -E '^\s*(ROOT|JOINT) ' "$dir/batch/mixamo_sad.bvh")" -eq 55 ] || fail "the plan's Mixamo clip is not on Mixamo's skeleton"
[ "$(grep -c -E '^\s*(ROOT|JOINT) ' "$dir/batch/mocapbank_happy.bvh")" -eq 19 ] || fail "the plan's mocapbank clip is not on its skeleton"
[ "$(grep -c -E '^\s*(ROOT|JOINT) ' "$dir/batch/walk_sad.bvh")" -eq 22 ] || fail "the plan's Bandai-Namco clip is not on its skeleton"
cmp -s "$dir/batch/mixamo_sad.bvh" "$dir/sad.bvh" || fail "the plan's Mixamo clip differs from the one generated alone"

# A joint map that leaves a limb out is refused, naming the joint.
printf '{"Hips": "Hips", "Spine": "Chest"}\n' >"$dir/map.json"
"$emovae" generate --model "$dir/m.safetensors" --content "$captures/mocapbank.bvh" --style "$sad" --joint-map "$dir/map.json" \
  --out "$dir/no.bvh" >"$dir/map.txt" 2>&1 && fail "a map without limbs was taken"
grep -q "map.json: the model's joint 'Chest' (the chest) is neither mapped nor named missing (null)" "$dir/map.txt" ||
  { cat "$dir/map.txt"; fail "the map's gap is not named"; }
[ -f "$dir/no.bvh" ] && fail "a refused map wrote a file"

# Not a BVH file, and not a usable gain.
"$emovae" generate --model "$dir/m.safetensors" --content /dev/null --style "$sad" --out "$dir/no.bvh" >"$dir/null.txt" 2>&1 &&
  fail "/dev/null was taken as a clip"
grep -q "/dev/null (--content): is a device, not a file: a BVH file is expected" "$dir/null.txt" || { cat "$dir/null.txt"; fail "/dev/null"; }
"$emovae" generate --model "$dir/m.safetensors" --content "$sad" --style "$sad" --gain nan --out "$dir/no.bvh" >"$dir/gain.txt" 2>&1 &&
  fail "--gain nan was taken"
grep -q "gain must lie in \[0, 10\], got nan" "$dir/gain.txt" || { cat "$dir/gain.txt"; fail "--gain nan"; }

# A damaged checkpoint in a study folder: the message says what to do.
mkdir "$dir/study"
printf 'not a checkpoint' >"$dir/study/model.safetensors"
"$emovae" study --seeds 1 --epochs 1 --evaluator-epochs 1 --out-dir "$dir/study" >"$dir/study.txt" 2>&1 &&
  fail "a study went on over a damaged checkpoint"
grep -q "delete $dir/study/model.safetensors to train it again from scratch (emovae study --retrain" "$dir/study.txt" ||
  { cat "$dir/study.txt"; fail "the damaged checkpoint's message does not say what to do"; }
# ... and what it says works.
"$emovae" study --seeds 1 --epochs 1 --evaluator-epochs 1 --out-dir "$dir/study" --retrain >"$dir/retrain.txt" 2>&1 ||
  { cat "$dir/retrain.txt"; fail "study --retrain did not train the damaged model again"; }
[ -f "$dir/study/report.html" ] || fail "study --retrain wrote no report"
echo "own skeletons and a new user's mistakes: checked"
