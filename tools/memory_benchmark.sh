#!/usr/bin/env bash
# Peak resident memory of a long streaming run (BENCHMARKS.md, "Memory"): one hour of trimmed
# cruise at 1 kHz (RK4, h = 0.001 s, 3.6 million steps) logged to MCAP at 100 Hz (360 000
# samples), measured with GNU time's "Maximum resident set size". Target: ≤ 64 MB.
#
#   cargo build --release && tools/memory_benchmark.sh [SCENARIO]
#
# Needs /usr/bin/time (Debian/Ubuntu: apt-get install time). Exits 1 above the target.
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=${1:-scenarios/long_cruise_1h.toml}
bin=target/release/windaxis
limit_kb=$((64 * 1024))
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "/usr/bin/time is missing (apt-get install time)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
/usr/bin/time -v "$bin" run "$scenario" -o "$out/run.mcap" >"$out/stdout" 2>"$out/stderr" || {
    cat "$out/stderr" >&2
    exit 2
}
peak_kb=$(sed -n 's/^\s*Maximum resident set size (kbytes): //p' "$out/stderr")
wall=$(sed -n 's/^\s*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$out/stderr")
size=$(stat -c %s "$out/run.mcap")
cat "$out/stdout"
echo "scenario: $scenario"
echo "MCAP: $size bytes"
echo "wall: $wall"
echo "peak RSS: $peak_kb kB ($((peak_kb / 1024)) MiB; target <= $((limit_kb / 1024)) MiB)"
[ "$peak_kb" -le "$limit_kb" ]
