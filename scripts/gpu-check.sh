#!/usr/bin/env bash
# The checks a machine with a GPU is for, in one short run, ending with one summary table:
#   1. the devices and the chosen one's memory and limits (emovae devices);
#   2. the Vulkan tests (ops, Philox, runtime, training, generation) on the GPU, under the
#      validation layers with synchronization validation where the layer is installed;
#   3. emovae bench train --profile (pairs/s of both backends, the time of each op);
#   4. the GEMM benchmarks (each checks its product before timing);
#   5. one epoch at --batch 4096 on the real data set (when EMOVAE_DATA points at it);
#   6. the generation of a 1,000,000-frame clip (emovae bench generate);
#   7. the Python package's tests (numpy results equal the command line's on the GPU too).
# Usage: scripts/gpu-check.sh [BUILD_DIR] [OUT_DIR]    (defaults: build, gpu-check)
# It builds BUILD_DIR with CMake if there is none (that needs the Debian packages of
# scripts/setup.sh); a build made elsewhere (same processor architecture) can be brought along
# instead, with libvulkan1 and libcairo2 unpacked where they are missing. Every step's output
# is kept in OUT_DIR/NN-name.log; a failing step is reported and the others still run.
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-gpu-check}
mkdir -p "$out"
summary=()

step() {  # step NAME COMMAND...: runs it, timing it, its output in OUT_DIR
  local name=$1 log="$out/$(printf %02d $((${#summary[@]} + 1)))-$1.log"
  shift
  local start=$SECONDS
  "$@" >"$log" 2>&1
  local rc=$?
  summary+=("| $name | $([ $rc -eq 0 ] && echo ok || echo "FAILED ($rc)") | $((SECONDS - start)) s | $log |")
  return $rc
}

if [ ! -x "$build/host/emovae" ]; then
  step build bash -c "cmake -S . -B '$build' -G Ninja -DCMAKE_BUILD_TYPE=Release && cmake --build '$build' -j $(nproc)"
fi
emovae="$build/host/emovae"
step devices "$emovae" devices
step vulkan-tests env EMOVAE_VALIDATION=1 ctest --test-dir "$build" --output-on-failure -j 4 \
  -R '^(Ops|Philox|Compute|Training|Generation)'
step profile "$emovae" bench train --profile
step gemm-benchmarks "$build/bench/emovae_bench_ops" --benchmark_filter=vulkan --benchmark_min_time=0.2
if [ -n "${EMOVAE_DATA:-}" ] && [ -d "$EMOVAE_DATA/data" ]; then
  step batch-4096 "$emovae" train --backend vulkan --batch 4096 --epochs 1 --out "$out/batch4096.safetensors"
fi
step generate-1M "$emovae" bench generate --backends vulkan --frames 1000000
step python ctest --test-dir "$build" --output-on-failure -R '^PythonPackage$'

{
  echo "gpu-check on $(hostname), $(date -u +%Y-%m-%dT%H:%MZ)"
  grep -m1 '^chosen' "$out/"*-devices.log
  echo
  echo "| step | result | time | log |"
  echo "|---|---|---|---|"
  printf '%s\n' "${summary[@]}"
  echo
  echo "training (pairs/s), from the profile step:"
  grep -E '^\| (cpu|vulkan) \|' "$out/"*-profile.log
  grep -E '^reductions' "$out/"*-profile.log
  echo
  echo "GEMM (GFLOP/s):"
  grep -E 'gemm/vulkan' "$out/"*-gemm-benchmarks.log | sed -E 's/ +/ /g'
  echo
  echo "generation:"
  grep -E '^\| vulkan' "$out/"*-generate-1M.log
  [ -f "$out/"*-batch-4096.log ] && grep -E '^epoch' "$out/"*-batch-4096.log
} | tee "$out/summary.md"
