#!/bin/sh
# emovae study and emovae sweep on Bandai-Namco-2's subset (a few epochs each): models
# conditioned on its six styles, the table workload of each content's first normal take with
# every styled take, its tables per style, its pictures, and the held-out protocol over its 10
# contents.
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
subset="$EMOVAE_DATA/../bandai-namco-2-subset"
[ -d "$subset/data" ] || { echo "no Bandai-Namco-2 subset beside the data set ($subset): skipped"; exit 77; }
"$emovae" study --backend cpu --data "$subset" --epochs 2 --evaluator-epochs 1 --seeds 1 --out-dir "$dir/study" >"$dir/study.log" 2>&1 ||
  { cat "$dir/study.log"; echo "FAIL: study on the second data set"; exit 1; }
s="$dir/study"
[ "$(head -1 "$s/fid.csv")" = "content,active,elderly,exhausted,feminine,masculine,youthful" ] ||
  { head -1 "$s/fid.csv"; echo "FAIL: the FID table's columns are not the six styles"; exit 1; }
# Ten content rows and the average, every cell a finite number.
[ "$(wc -l <"$s/fid.csv")" -eq 12 ] || { cat "$s/fid.csv"; echo "FAIL: not 10 contents and the average"; exit 1; }
awk -F, 'NR > 1 { for (i = 2; i <= 7; ++i) if ($i !~ /^[0-9]+\.[0-9]+$/) bad = 1 } END { exit bad }' "$s/fid.csv" ||
  { cat "$s/fid.csv"; echo "FAIL: a FID cell is not a number"; exit 1; }
for row in 'generated,1,' 'reference: real styled takes,1,' 'reference: alpha 0, decoded as normal,1,'; do
  grep -q "^$row" "$s/results.csv" || { cat "$s/results.csv"; echo "FAIL: results.csv lacks '$row'"; exit 1; }
done
head -1 "$s/results.csv" | grep -q '^row,seeds,style (angles) mean,' || { head -1 "$s/results.csv"; echo "FAIL: the targets are not called styles"; exit 1; }
grep -q '^target style recognised (poses),' "$s/recognition.csv" || { cat "$s/recognition.csv"; echo "FAIL: recognition per style"; exit 1; }
grep -q 'chance: 14% for style, 10% for content' "$s/report.md" || { cat "$s/report.md"; echo "FAIL: chance of 7 styles, 10 contents"; exit 1; }
# Its pictures: the FID heat map, the loss curves, change sheets of the first content in two styles.
for f in fid.png model_loss.png evaluator_loss.png walk_active.png walk_elderly.png report.html; do
  [ -s "$s/$f" ] || { ls "$s"; echo "FAIL: the study wrote no $f"; exit 1; }
done
grep -q '"under":' "$s/report.html" || { echo "FAIL: report.html holds no clips over their content"; exit 1; }

# The held-out protocol: two folds of five contents, each model trained without their styled takes.
"$emovae" sweep --backend cpu --data "$subset" --variants residual-weak-0-gain1.25 --seeds 1 --epochs 1 --evaluator-epochs 1 \
  --folds 2 --no-table --out-dir "$dir/sweep" >"$dir/sweep.log" 2>&1 || { cat "$dir/sweep.log"; echo "FAIL: sweep on the second data set"; exit 1; }
grep -q '^residual-weak-0-gain1.25,held-out,1,' "$dir/sweep/frontier.csv" || { cat "$dir/sweep/frontier.csv"; echo "FAIL: no held-out figures"; exit 1; }
grep -q 'Folds (contents whose styled takes each model never saw): {raise-up-both-hands, raise-up-right-hand, walk, walk-turn-right, wave-left-hand} {raise-up-left-hand, run, walk-turn-left, wave-both-hands, wave-right-hand}' "$dir/sweep/report.md" ||
  { cat "$dir/sweep/report.md"; echo "FAIL: the folds are not the 10 contents dealt in two"; exit 1; }
echo "Bandai-Namco-2's subset: study tables per style, pictures, and the held-out protocol over its 10 contents"
