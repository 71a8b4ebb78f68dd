#!/bin/sh
# The same study twice, from the same seed on the same backend (a few epochs each): the tables
# it writes are byte for byte the same.
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
for run in a b; do
  "$emovae" study --backend cpu --epochs 2 --evaluator-epochs 1 --seeds 1 --out-dir "$dir/$run" >"$dir/$run.log" 2>&1 ||
    { cat "$dir/$run.log"; echo "FAIL: study $run"; exit 1; }
done
for table in fid.csv results.csv recognition.csv; do
  cmp "$dir/a/$table" "$dir/b/$table" || { echo "FAIL: $table differs between two runs of one seed"; exit 1; }
done
# report.html: the results tables as HTML, the kick sheets embedded, clips for the player.
for f in report.html kick_sad.png kick_happy.png; do
  [ -s "$dir/a/$f" ] || { echo "FAIL: the study wrote no $f"; exit 1; }
done
grep -q '<td>generated</td>' "$dir/a/report.html" || { echo "FAIL: report.html holds no results table"; exit 1; }
grep -q 'src="data:image/png;base64,' "$dir/a/report.html" || { echo "FAIL: report.html embeds no picture"; exit 1; }
grep -q '"under":' "$dir/a/report.html" || { echo "FAIL: report.html holds no clips over their content"; exit 1; }
echo "two studies from one seed wrote identical tables, and report.html"
