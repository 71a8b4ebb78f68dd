#!/bin/sh
# The temporal model from the command line, briefly: it trains and generates a kick in a style
# from the label alone, a study of it writes its tables and report, a sweep scores it on the
# held-out folds, and emovae bench times its step on both backends beside its FLOPs.
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
fail() { cat "$dir/log"; echo "FAIL: $1"; exit 1; }
"$emovae" train --variant temporal --backend cpu --epochs 2 --out "$dir/t.safetensors" >"$dir/log" 2>&1 || fail "train"
grep -q 'recon .* transfer .* cycle .* smooth' "$dir/log" || fail "the log has not the temporal model's terms"
kick="$EMOVAE_DATA/data/dataset-1_kick_normal_001.bvh"
"$emovae" generate --model "$dir/t.safetensors" --content "$kick" --emotion sad --backend cpu --out "$dir/kick_sad.bvh" \
  >"$dir/log" 2>&1 || fail "generate from a label"
frames() { awk '/^Frames:/ { print $2 }' "$1"; }
[ "$(frames "$dir/kick_sad.bvh")" = "$(frames "$kick")" ] || fail "the kick's frame count changed"
cmp -s "$dir/kick_sad.bvh" "$kick" && fail "the kick came back unchanged"
"$emovae" study --backend cpu --variant temporal --epochs 2 --evaluator-epochs 1 --seeds 1 --out-dir "$dir/study" \
  >"$dir/log" 2>&1 || fail "study"
for f in fid.csv results.csv recognition.csv report.html kick_sad.png; do
  [ -s "$dir/study/$f" ] || fail "the study wrote no $f"
done
"$emovae" sweep --backend cpu --variants temporal --seeds 1 --epochs 1 --evaluator-epochs 1 --folds 2 --no-table \
  --out-dir "$dir/sweep" >"$dir/log" 2>&1 || fail "sweep"
[ -s "$dir/sweep/temporal/seed1/fold1.json" ] || fail "the sweep scored no fold"
grep -q '^| temporal | 1 |' "$dir/sweep/report.md" || fail "the sweep's report has no row for it"
"$emovae" bench train --variant temporal --repeats 1 >"$dir/log" 2>&1 || fail "bench"
grep -q 'temporal (temporal): .* FLOPs per frame' "$dir/log" || fail "bench gives no FLOPs"
grep -q '^| vulkan | 256 |' "$dir/log" || fail "bench did not time the Vulkan step"
echo "the temporal model trained, generated from a label, studied, swept and was timed"
