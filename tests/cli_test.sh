#!/bin/sh
# What a user meets at the command line: the version; a data set folder with one bad JSON and
# fifteen bad BVH files, every one named in one run, exit status 1; a missing input named as
# missing (before anything else is said about it).
emovae="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$emovae" --version | grep -q '^emovae [0-9]' || fail "--version"

mkdir -p "$dir/set/cfg" "$dir/set/data"
printf 'dataset-1_walk\n' >"$dir/set/cfg/content_label.txt"
printf 'dataset-1_normal\n' >"$dir/set/cfg/style_label.txt"
good='HIERARCHY
ROOT a
{
  OFFSET 0 0 0
  CHANNELS 3 Xposition Yposition Zposition
  End Site
  {
    OFFSET 0 1 0
  }
}
MOTION
Frames: 1
Frame Time: 0.033333
1 2 3'
for i in 01 02 03 04 05 06 07 08 09 10 11 12 13 14 15 16 17; do
  printf '%s\n' "$good" >"$dir/set/data/dataset-1_walk_normal_0$i.bvh"
  printf '{"content": 0, "style": 0}\n' >"$dir/set/data/dataset-1_walk_normal_0$i.json"
done
printf '{"content": 0,\n' >"$dir/set/data/dataset-1_walk_normal_001.json"  # bad JSON
for i in 03 04 05 06 07 08 09 10 11 12 13 14 15 16 17; do                 # fifteen bad BVH files
  printf 'HIERARCHY\nROOT a\n{\n  OFFSET 0 0 x\n' >"$dir/set/data/dataset-1_walk_normal_0$i.bvh"
done
"$emovae" dataset --data "$dir/set" >"$dir/out.txt" 2>&1 && fail "a bad data set exited 0"
grep -q '16 bad file(s)' "$dir/out.txt" || { cat "$dir/out.txt"; fail "not every problem counted"; }
grep -q 'dataset-1_walk_normal_001.json: not valid JSON' "$dir/out.txt" || fail "the bad JSON is not named"
for i in 03 04 05 06 07 08 09 10 11 12 13 14 15 16 17; do
  grep -q "dataset-1_walk_normal_0$i.bvh:4:" "$dir/out.txt" || fail "bad BVH 0$i not named with its line"
done

"$emovae" generate --model "$dir/none.safetensors" --content nope.bvh --style x.bvh --out o.bvh >"$dir/gen.txt" 2>&1 &&
  fail "a missing model exited 0"
grep -q 'none.safetensors (--model): no such file' "$dir/gen.txt" || { cat "$dir/gen.txt"; fail "missing model"; }
: >"$dir/m.safetensors"
"$emovae" generate --model "$dir/m.safetensors" --content nope.bvh --style x.bvh --out o.bvh >"$dir/gen.txt" 2>&1
grep -q 'nope.bvh (--content): no such file' "$dir/gen.txt" || { cat "$dir/gen.txt"; fail "missing content"; }
# The benchmarks take --threads as every command does, and say which kernels run on how many.
"$emovae" bench train --backends cpu --threads 1 --repeats 1 >"$dir/bench.txt" 2>&1 || { cat "$dir/bench.txt"; fail "bench train"; }
kernels='^cpu (\(Eigen [0-9.]*\|OpenBLAS [0-9.]*, [A-Za-z0-9]* kernels.*\), 1 threads)'
grep -q "$kernels" "$dir/bench.txt" || { cat "$dir/bench.txt"; fail "bench train --threads 1"; }
# Each row's GFLOP/s is the products' FLOPs per pair times its pairs/s, so kinds compare.
awk -F'|' '/^\| cpu \| 64 \|/ { got = 1; bad = bad || $5 + 0 <= 0 } END { exit !got || bad }' "$dir/bench.txt" &&
  grep -q '| pairs/s | GFLOP/s |' "$dir/bench.txt" || { cat "$dir/bench.txt"; fail "bench train GFLOP/s"; }
"$emovae" bench generate --backends cpu --threads 1 --frames 100 >"$dir/bench.txt" 2>&1 || { cat "$dir/bench.txt"; fail "bench generate"; }
grep -q "$kernels" "$dir/bench.txt" || { cat "$dir/bench.txt"; fail "bench generate --threads 1"; }
# Every model kind's generation is timed (the style-code model's from a style clip's code).
for variant in temporal style-code; do
  "$emovae" bench generate --backends cpu --threads 1 --frames 100 --variant $variant >"$dir/bench.txt" 2>&1 &&
    grep -q '^| cpu | 100 | ' "$dir/bench.txt" || { cat "$dir/bench.txt"; fail "bench generate --variant $variant"; }
done
# EMOVAE_BLAS=eigen takes Eigen's products; a name it does not know is refused.
EMOVAE_BLAS=eigen "$emovae" bench generate --backends cpu --threads 1 --frames 100 >"$dir/bench.txt" 2>&1 ||
  { cat "$dir/bench.txt"; fail "EMOVAE_BLAS=eigen"; }
grep -q '^cpu (Eigen [0-9.]*, 1 threads)' "$dir/bench.txt" || { cat "$dir/bench.txt"; fail "EMOVAE_BLAS=eigen is not Eigen"; }
EMOVAE_BLAS=mkl "$emovae" bench generate --backends cpu --threads 1 --frames 100 >"$dir/bench.txt" 2>&1 &&
  fail "EMOVAE_BLAS=mkl was taken"
grep -q 'EMOVAE_BLAS=mkl: expected eigen or openblas' "$dir/bench.txt" || { cat "$dir/bench.txt"; fail "EMOVAE_BLAS=mkl"; }
echo "cli checks passed"
