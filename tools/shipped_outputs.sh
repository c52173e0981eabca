#!/usr/bin/env bash
# Flies every shipped scenario with WINDAXIS (a windaxis binary), writing each one's CSV, MCAP
# and printed output into DIR, and the CSVs' SHA-256 sums into DIR/sums.txt: run it for two
# trees and `diff -r` the two directories (less the .mcap files, which hold no run-independent
# bytes to compare: use `windaxis verify`) to see whether a change moved any output.
# Usage: tools/shipped_outputs.sh WINDAXIS DIR
set -euo pipefail
bin=$(realpath "$1")
out=$2
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
cd "$out"
export WINDAXIS_NESC_DIR=${WINDAXIS_NESC_DIR:-$root/data/nesc}
for f in "$root"/scenarios/*.toml "$root"/scenarios/nesc/*.toml; do
    name=$(basename "$f" .toml)
    "$bin" run "$f" -o "$name.mcap" --csv "$name.csv" >"$name.log" 2>&1 ||
        echo "$name: exit $?" >>failures.txt
done
sha256sum ./*.csv >sums.txt
