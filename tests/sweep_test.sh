#!/bin/sh
# emovae sweep, briefly (one variant and the same models at another gain, one seed, one epoch,
# two folds): it says how long it will take before it starts, writes the frontier and the
# report, and run again it resumes: nothing left to train or score, the same report.
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
sweep() {
  "$emovae" sweep --backend cpu --variants residual-weak-0 residual-weak-0-gain1.25 --seeds 1 --epochs 1 --evaluator-epochs 1 --folds 2 \
    --no-table --format svg --out-dir "$dir/sweep" >"$dir/$1.log" 2>&1 || { cat "$dir/$1.log"; echo "FAIL: sweep ($1)"; exit 1; }
}
sweep first
grep -q '4 of 4 models left, about' "$dir/first.log" || { cat "$dir/first.log"; echo "FAIL: no estimate before starting"; exit 1; }
for f in frontier.csv frontier_angles.svg frontier_poses.svg report.md report.html kick_sad.svg kick_happy.svg references.json evaluator.safetensors \
  residual-weak-0/seed1/fold0.json residual-weak-0/seed1/fold1.safetensors \
  residual-weak-0-gain1.25/seed1/fold1.json; do
  [ -s "$dir/sweep/$f" ] || { echo "FAIL: no $f"; exit 1; }
done
grep -q '<svg' "$dir/sweep/frontier_angles.svg" || { echo "FAIL: the frontier is not SVG"; exit 1; }
grep -q '<td>residual-weak-0-gain1.25</td>' "$dir/sweep/report.html" || { echo "FAIL: report.html holds no frontier table"; exit 1; }
grep -q 'src="data:image/svg+xml;base64,' "$dir/sweep/report.html" || { echo "FAIL: report.html embeds no frontier"; exit 1; }
grep -q '^| residual-weak-0-gain1.25 | 1 |' "$dir/sweep/report.md" || { cat "$dir/sweep/report.md"; echo "FAIL: no row for the gain variant"; exit 1; }
[ ! -e "$dir/sweep/residual-weak-0-gain1.25/seed1/fold0.safetensors" ] || { echo "FAIL: the gain variant trained models of its own"; exit 1; }
cmp -s "$dir/sweep/residual-weak-0/seed1/fold0.json" "$dir/sweep/residual-weak-0-gain1.25/seed1/fold0.json" &&
  { echo "FAIL: the gain variant scored the same clips as gain 1"; exit 1; }
cp "$dir/sweep/report.md" "$dir/report_first.md"
sweep again
grep -q '0 of 4 models left' "$dir/again.log" || { cat "$dir/again.log"; echo "FAIL: the second run did not resume"; exit 1; }
cmp "$dir/report_first.md" "$dir/sweep/report.md" || { echo "FAIL: the resumed sweep's report differs"; exit 1; }
echo "the sweep estimated its time, drew its frontier and resumed"
