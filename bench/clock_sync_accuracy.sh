#!/bin/bash
# Clock-transfer and delay-estimate accuracy on the veth link with three clocks (leader +1 h,
# follower 0 h at +100 ppm, netshim +2 h at -100 ppm; follower->leader a constant 80 ms in the
# shim): runs the distributed.three_clocks case RUNS times (root: network + time namespaces) and
# prints, per run, each estimated offset's error against the namespaces' true offset and the
# leader's filtered delay estimate's p99 error against the shim's 80 ms, then the medians.
#   sudo bash bench/clock_sync_accuracy.sh [BUILD_DIR=build] [RUNS=5]
# Goals (issue 11): offset within 200 us after 2 s; delay estimate within 0.5 ms (p99).
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=$(readlink -f "${1:-$ROOT/build}")
N=${2:-5}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for i in $(seq 1 "$N"); do
  bash "$ROOT/tests/distributed_integration.sh" "$B" "$ROOT" three_clocks > "$out" 2>&1
  rc=$?
  [ $rc = 77 ] && { grep SKIPPED "$out"; exit 77; }
  f=$(grep -oP '^follower: offset .* error \K[-+0-9.]+' "$out")
  s=$(grep -oP '^netshim: offset .* error \K[-+0-9.]+' "$out")
  d=$(grep -oP 'filtered estimate p99 error \K[0-9.]+' "$out")
  load=$(cut -d' ' -f1 /proc/loadavg)
  echo "run $i: test rc $rc, follower offset error ${f:-?} us, netshim ${s:-?} us, delay estimate p99 error ${d:-?} ms (load $load)"
  echo "$f $s $d" >> "$out.all"
done
/usr/bin/python3 - "$out.all" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1]) if len(l.split()) == 3]
if not rows: sys.exit("no complete run")
f, s, d = zip(*rows)
med = statistics.median
print(f"median over {len(rows)} runs: |follower offset error| {med(map(abs, f)):.1f} us, |netshim| {med(map(abs, s)):.1f} us "
      f"(goal < 200 us); delay estimate p99 error {med(d):.3f} ms (goal < 0.5 ms); worst {max(d):.3f} ms")
PY
rm -f "$out.all"
