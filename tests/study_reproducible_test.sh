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
echo "two studies from one seed wrote identical tables"
