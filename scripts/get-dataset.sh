#!/usr/bin/env bash
# Fetches Bandai-Namco-Research-Motiondataset-N (N = 1, the default, or 2; CC BY-NC 4.0,
# (c) Bandai Namco Research Inc.) from its public GitHub repository into DIR (default:
# ./bandai-namco-N), as the layout emovae reads: DIR/data/*.bvh, DIR/data/*.json, DIR/cfg/,
# DIR/LICENSE. Needs git (or curl) and unzip, and internet access. Then: export EMOVAE_DATA=DIR
# (or pass --data DIR).
#   scripts/get-dataset.sh [DIR]        the first data set (174 motions, 40 MB)
#   scripts/get-dataset.sh 2 [DIR]      the second (2,902 motions, 515 MB)
set -euo pipefail
number=1
if [ "${1:-}" = 1 ] || [ "${1:-}" = 2 ]; then
  number=$1
  shift
fi
dir=${1:-bandai-namco-$number}
repo=https://github.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if command -v git >/dev/null; then
  git clone --depth 1 "$repo" "$work/repo"
else
  curl -fsSL "$repo/archive/refs/heads/master.zip" -o "$work/repo.zip"
  unzip -q "$work/repo.zip" -d "$work"
  mv "$work"/Bandai-Namco-Research-Motiondataset-* "$work/repo"
fi
src="$work/repo/dataset/Bandai-Namco-Research-Motiondataset-$number"
[ -d "$src" ] || { echo "the repository has no dataset/Bandai-Namco-Research-Motiondataset-$number (its layout changed?)" >&2; exit 1; }
mkdir -p "$dir"
cp -r "$src/cfg" "$dir/"
cp "$src/LICENSE"* "$dir/" 2>/dev/null || cp "$work/repo/LICENSE"* "$dir/" 2>/dev/null || true
cp "$src/README"* "$dir/" 2>/dev/null || true
mkdir -p "$dir/data"
if compgen -G "$src/data/*.bvh" >/dev/null; then  # the repository holds the files themselves
  cp "$src"/data/dataset-"$number"_* "$dir/data/"
else  # or only data.zip
  unzip -q -o "$src/data.zip" -d "$work/data"
  find "$work/data" -name "dataset-${number}_*" \( -name '*.bvh' -o -name '*.json' \) -exec cp {} "$dir/data/" \;
fi
echo "$(ls "$dir/data"/*.bvh | wc -l) motions in $dir/data; export EMOVAE_DATA=$(cd "$dir" && pwd)"
