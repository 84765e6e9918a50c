#!/bin/bash
# Wake-up latency of phaselead's 1 kHz PeriodicLoop next to cyclictest, run at the same time on
# the same machine, same priority and interval (cyclictest -m -p 80 -i 1000), so both see the
# same load. Prints both in cyclictest's terms and the p99.9 ratio. Not a test: numbers only.
#   bench/loop_vs_cyclictest.sh [BUILD_DIR] [SECONDS]
# Needs root (SCHED_FIFO, mlockall) for meaningful numbers; runs best-effort otherwise.
set -euo pipefail
BUILD=${1:-build}
SECS=${2:-30}
TOOL="$BUILD/apps/latency/phaselead-latency"
[ -x "$TOOL" ] || { echo "missing $TOOL (build target phaselead-latency)"; exit 1; }
command -v cyclictest >/dev/null || { echo "cyclictest not found (apt-get install rt-tests)"; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
LOOPS=$((SECS * 1000))
"$TOOL" loop --duration "$SECS" --priority 80 > "$OUT/phaselead.json" &
P1=$!
cyclictest -m -p 80 -i 1000 -l "$LOOPS" -q -h 20000 > "$OUT/cyclictest.txt" 2>&1 &
P2=$!
wait $P1 $P2 || true
/usr/bin/python3 - "$OUT/phaselead.json" "$OUT/cyclictest.txt" <<'PY'
import json, sys
pl = json.load(open(sys.argv[1]))["loop"]["latency_us"]
hist, mn, avg, mx, overflows = {}, None, None, None, 0
for line in open(sys.argv[2]):
    s = line.split()
    if not s: continue
    if s[0].isdigit() and len(s) >= 2:
        hist[int(s[0])] = int(s[1])
    elif line.startswith("# Min Latencies"): mn = float(s[-1])
    elif line.startswith("# Avg Latencies"): avg = float(s[-1])
    elif line.startswith("# Max Latencies"): mx = float(s[-1])
    elif line.startswith("# Histogram Overflows"): overflows = int(s[-1])
total = sum(hist.values()) + overflows
def q(p):
    # upper edge of the 1-us bin holding quantile p (as phaselead's LoopStatistics reports)
    target, cum = p * total, 0
    for b in sorted(hist):
        cum += hist[b]
        if cum >= target: return min(b + 1, mx)
    return mx
ct = {"min": mn, "avg": avg, "p50": q(0.5), "p99": q(0.99), "p99_9": q(0.999), "max": mx}
print(f"{'wake-up latency [us]':<22}{'min':>8}{'avg':>9}{'p50':>8}{'p99':>8}{'p99.9':>9}{'max':>9}")
for name, d in (("phaselead loop", pl), ("cyclictest -p80", ct)):
    print(f"{name:<22}{d['min']:>8.1f}{d['avg']:>9.1f}{d['p50']:>8.1f}{d['p99']:>8.1f}{d['p99_9']:>9.1f}{d['max']:>9.1f}")
r = pl["p99_9"] / ct["p99_9"] if ct["p99_9"] else float("nan")
print(f"p99.9 ratio phaselead/cyclictest = {r:.2f} (goal <= 1.5)")
print(json.dumps({"phaselead": pl, "cyclictest": ct, "p99_9_ratio": r}))
PY
