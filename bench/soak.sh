#!/bin/bash
# Soak run: leader, follower and netshim for MINUTES in a private network namespace (as root),
# authenticated, per-direction LCM groups, the follower's clock an hour ahead of the leader's
# (a time namespace) so that its clock-offset estimate is checked against a known truth over
# the whole run. bench/soak_report.py then writes the per-minute table (RSS, wake-up p99.9, late
# wake-ups, stale ticks, clock-offset and delay-estimate errors), the totals (deadline misses,
# real messages lost, replay-window rejections), the goals and OUT_DIR/soak.png. Not a test.
#   bench/soak.sh MINUTES [BUILD_DIR=build] [OUT_DIR=soak_out]
set -uo pipefail
MIN="${1:?usage: bench/soak.sh MINUTES [BUILD_DIR] [OUT_DIR]}"
BUILD="$(readlink -f "${2:-build}")"
OUT="$(readlink -m "${3:-soak_out}")"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
B="$BUILD/apps"
SCEN="$SRC/scenarios/fig19_triangular_one_port.toml"
[[ "$MIN" =~ ^[0-9]+$ ]] && [ "$MIN" -ge 1 ] && [ "$MIN" -le 1440 ] || { echo "MINUTES must be 1..1440"; exit 2; }
[ "$(id -u)" = 0 ] || { echo "soak.sh needs root (private network namespace)"; exit 2; }
for t in leader follower netshim keygen; do
  [ -x "$B/$t/phaselead-$t" ] || { echo "$B/$t/phaselead-$t not built"; exit 2; }
done
mkdir -p "$OUT" && rm -f "$OUT"/*.csv "$OUT"/*.json "$OUT"/session.key "$OUT"/rss.txt
"$B/keygen/phaselead-keygen" "$OUT/session.key" > /dev/null || exit 1
export PHASELEAD_KEY_FILE="$OUT/session.key"
SECS=$((MIN * 60))
RUN_S=$((SECS + 20))  # 20 s past the last RSS sample: the end of the run (log writing) is not sampled
echo "soak: $MIN min in a private namespace, logs in $OUT"
FOLLOWER_CLOCK_S=3600
unshare -n bash -c '
  ip link set lo up multicast on && ip route add 224.0.0.0/4 dev lo || exit 1
  B=$1; S=$2; D=$3; T=$4; FC=$5
  "$B/netshim/phaselead-netshim" "$S" --duration "$T" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
  unshare --fork --time --monotonic "$FC" "$B/follower/phaselead-follower" "$S" --duration "$T" --link-timeout 0 \
    --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
  "$B/leader/phaselead-leader" "$S" --duration "$T" --link-timeout 0 --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
  sleep 1
  FP=$(pgrep -P $FO || echo $FO)  # the follower itself, the child of unshare --fork
  for ((m = 1; m <= (T - 20) / 60; ++m)); do
    sleep 60
    rss() { awk "/^VmRSS/ {print \$2}" /proc/$1/status 2>/dev/null || echo -1; }
    echo "$m $(rss $LE) $(rss $FP) $(rss $SH)" >> "$D/rss.txt"
  done
  wait $LE; RL=$?; wait $FO; RF=$?; wait $SH; RS=$?
  echo "exit codes: leader $RL follower $RF netshim $RS"; echo "$RL $RF $RS" > "$D/exit_codes"
  [ $RL = 0 ] && [ $RF = 0 ] && [ $RS = 0 ]' _ "$B" "$SCEN" "$OUT" "$RUN_S" "$FOLLOWER_CLOCK_S"; RC=$?
/usr/bin/python3 "$SRC/bench/soak_report.py" "$OUT" "$FOLLOWER_CLOCK_S" || exit 1
[ $RC = 0 ] || { echo "soak run failed (a process exited non-zero: see $OUT/*.log)"; exit 1; }
