#!/bin/sh
# emovae sweep as separate job processes (as a Slurm job array or GNU parallel would run it):
# --list-jobs gives job 0, the model jobs and the report; a model job before job 0 is refused;
# the report of no finished model job says so; the model jobs run two at a time, then --report
# writes the same report and frontier as one `emovae sweep` in one process.
emovae="$1"
. "$(dirname "$0")/with_data_set.sh"
args="--backend cpu --variants residual-weak-0 residual-weak-0-gain1.25 --seeds 1 --epochs 1 --evaluator-epochs 1 --folds 2 --no-table --format svg"
"$emovae" sweep $args --out-dir "$dir/one" >"$dir/one.log" 2>&1 || { cat "$dir/one.log"; echo "FAIL: the one-process sweep"; exit 1; }
"$emovae" sweep $args --out-dir "$dir/jobs" --list-jobs >"$dir/jobs.txt" 2>"$dir/list.log" ||
  { cat "$dir/list.log"; echo "FAIL: --list-jobs"; exit 1; }
[ "$(grep -c -- ' --job [0-9]' "$dir/jobs.txt")" -eq 5 ] || { cat "$dir/jobs.txt"; echo "FAIL: expected jobs 0..4"; exit 1; }
grep -q -- ' --report$' "$dir/jobs.txt" || { cat "$dir/jobs.txt"; echo "FAIL: no report line"; exit 1; }
line() { grep -- "$1" "$dir/jobs.txt" | sed 's/ *#.*$//'; }

if sh -c "$(line ' --job 1 ')" >"$dir/early.log" 2>&1; then echo "FAIL: a model job ran before job 0"; exit 1; fi
grep -q 'job 0 (the evaluator and the references) is not done' "$dir/early.log" || { cat "$dir/early.log"; echo "FAIL: unclear refusal"; exit 1; }
sh -c "$(line ' --job 0$')" >"$dir/job0.log" 2>&1 || { cat "$dir/job0.log"; echo "FAIL: job 0"; exit 1; }
sh -c "$(line ' --report$')" >"$dir/partial.log" 2>&1 || { cat "$dir/partial.log"; echo "FAIL: the report of no model job"; exit 1; }
grep -q '^Partial: 0 of 4 model jobs done' "$dir/jobs/report.md" || { cat "$dir/jobs/report.md"; echo "FAIL: the partial report does not say so"; exit 1; }

# The model jobs, two processes at a time.
for k in 1 2 3 4; do
  sh -c "$(line " --job $k ")" >"$dir/job$k.log" 2>&1 &
  [ $((k % 2)) -eq 0 ] && wait
done
wait
for k in 1 2 3 4; do
  grep -q 'emovae:' "$dir/job$k.log" && { cat "$dir/job$k.log"; echo "FAIL: job $k"; exit 1; }
done
sh -c "$(line ' --report$')" >"$dir/report.log" 2>&1 || { cat "$dir/report.log"; echo "FAIL: the report"; exit 1; }
for f in report.md frontier.csv; do
  cmp "$dir/one/$f" "$dir/jobs/$f" || { diff "$dir/one/$f" "$dir/jobs/$f"; echo "FAIL: $f differs from the one-process sweep's"; exit 1; }
done
[ -s "$dir/jobs/report.html" ] || { echo "FAIL: no report.html"; exit 1; }
echo "a sweep run as 5 job processes wrote the same report as one process"
