# Sourced by the command-line tests that need the data set: skips (exit 77, CTest's skip code)
# where EMOVAE_DATA does not point at it, and gives the test a scratch folder $dir, removed on exit.
if [ -z "$EMOVAE_DATA" ] || [ ! -d "$EMOVAE_DATA/data" ]; then
  echo "EMOVAE_DATA does not point at the data set: skipped"
  exit 77
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
