#!/bin/sh
# emovae dataset on Bandai-Namco-Research-Motiondataset-2 (its subset in shared/, beside the
# first data set): labels of another prefix and seven styles, counted exactly as SUBSET.md
# gives them (takes 001 and 002 of 10 contents x 7 styles: 140 motions, 22,005 frames).
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
subset="$EMOVAE_DATA/../bandai-namco-2-subset"
[ -d "$subset/data" ] || { echo "no Bandai-Namco-2 subset beside the data set ($subset): skipped"; exit 77; }
"$emovae" dataset --data "$subset" >"$dir/out.txt" 2>&1 || { cat "$dir/out.txt"; echo "FAIL: emovae dataset"; exit 1; }
grep -q '^all: 140 motions / 22005 frames$' "$dir/out.txt" || { cat "$dir/out.txt"; echo "FAIL: the totals"; exit 1; }
for style in active elderly exhausted feminine masculine normal youthful; do
  grep -Eq "^\| $style +\| +20 \| +[0-9]+ \|$" "$dir/out.txt" || { cat "$dir/out.txt"; echo "FAIL: style $style"; exit 1; }
done
[ "$(grep -Ec '^\| [a-z-]+ +\| +14 \| +[0-9]+ \|$' "$dir/out.txt")" -eq 10 ] || { cat "$dir/out.txt"; echo "FAIL: 10 contents of 14 motions"; exit 1; }
# The style rows' frames add up to the total.
sum=$(awk -F'|' '/^\| (active|elderly|exhausted|feminine|masculine|normal|youthful) /{s+=$4} END{print s}' "$dir/out.txt")
[ "$sum" -eq 22005 ] || { echo "FAIL: the styles' frames add up to $sum"; exit 1; }
grep -q '^split: content set (normal) 20 motions' "$dir/out.txt" || { cat "$dir/out.txt"; echo "FAIL: the split"; exit 1; }
# The evaluator (all frames, no conditioning) trains on it; the style-transfer model, conditioned
# on the paper's four emotions, which this data set lacks, refuses to train on nothing.
"$emovae" train-evaluator --backend cpu --data "$subset" --epochs 1 --out "$dir/evaluator.safetensors" >"$dir/ev.log" 2>&1 ||
  { cat "$dir/ev.log"; echo "FAIL: the evaluator on the second data set"; exit 1; }
grep -q '22005 pairs per epoch' "$dir/ev.log" || { cat "$dir/ev.log"; echo "FAIL: the evaluator's pairs"; exit 1; }
if "$emovae" train --backend cpu --data "$subset" --epochs 1 --out "$dir/m.safetensors" >"$dir/train.log" 2>&1; then
  echo "FAIL: a style model trained on no pairs"; exit 1
fi
grep -q 'nothing to train: the data has no pairs of a normal take and a take in angry, happy, sad, tired' "$dir/train.log" ||
  { cat "$dir/train.log"; echo "FAIL: unclear refusal"; exit 1; }
[ ! -e "$dir/m.safetensors" ] || { echo "FAIL: a checkpoint was written"; exit 1; }
echo "Bandai-Namco-2's subset: 140 motions / 22,005 frames, 7 styles x 20, 10 contents x 14; the evaluator trains on it"
