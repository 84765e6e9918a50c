#!/bin/bash
# LCM publish -> receive round trip through phaselead's comm thread + SPSC queues, next to a raw
# LCM ping-pong, in the same run (alternating blocks so both see the same load). Also one way:
# sender push -> message accepted in the receiver's SPSC (comm) vs publish -> handler (raw); in
# the real processes the 1 kHz thread polls its queue each tick, so one way is the transport
# overhead the control loop sees, while the ping-pong adds two consumer wake-ups per direction. Runs inside a
# private network namespace when root (lo multicast; no traffic leaves the machine), else on the
# host's lo with ttl=0. Not a test: numbers only.
#   bench/transport_vs_raw_lcm.sh [BUILD_DIR] [ROUND_TRIPS_PER_BLOCK] [BLOCKS]
set -euo pipefail
BUILD=${1:-build}
N=${2:-3000}
BLOCKS=${3:-3}
TOOL="$(readlink -f "$BUILD")/apps/latency/phaselead-latency"
[ -x "$TOOL" ] || { echo "missing $TOOL (build target phaselead-latency)"; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
URL="udpm://239.255.76.67:7671?ttl=0"
body() {
  for b in $(seq 1 "$BLOCKS"); do
    "$TOOL" pingpong --mode raw --count "$N" --lcm-url "$URL" > "$OUT/raw_$b.json"
    "$TOOL" pingpong --mode comm --count "$N" --lcm-url "$URL" > "$OUT/comm_$b.json"
  done
}
if [ "$(id -u)" = 0 ] && [ -z "${PHASELEAD_IN_NETNS:-}" ]; then
  export PHASELEAD_IN_NETNS=1 TOOL N BLOCKS OUT URL
  unshare -n bash -c "ip link set lo up multicast on; ip route add 224.0.0.0/4 dev lo; $(declare -f body); body"
else
  body
fi
/usr/bin/python3 - "$OUT" "$BLOCKS" <<'PY'
import json, sys, statistics
d, blocks = sys.argv[1], int(sys.argv[2])
res = {m: [json.load(open(f"{d}/{m}_{b}.json"))["round_trip_us"] for b in range(1, blocks + 1)] for m in ("raw", "comm")}
print(f"{'round trip [us]':<26}{'p50':>8}{'p99':>8}{'p99.9':>9}{'max':>9}")
for m, label in (("raw", "raw LCM ping-pong"), ("comm", "comm thread + SPSC")):
    for i, r in enumerate(res[m]):
        print(f"{label + f' #{i+1}':<26}{r['p50']:>8.1f}{r['p99']:>8.1f}{r['p99_9']:>9.1f}{r['max']:>9.1f}")
med = {m: {k: statistics.median(r[k] for r in res[m]) for k in ("p50", "p99", "p99_9")} for m in res}
ow = {m: [json.load(open(f"{d}/{m}_{b}.json"))["one_way_us"] for b in range(1, blocks + 1)] for m in ("raw", "comm")}
owm = {m: {k: statistics.median(r[k] for r in ow[m]) for k in ("p50", "p99", "p99_9")} for m in ow}
print("one way (sender push -> receiver SPSC / handler; 1 us resolution):")
for k in ("p50", "p99"):
    print(f"  median {k}: raw {owm['raw'][k]:.1f} us, comm {owm['comm'][k]:.1f} us, ratio {owm['comm'][k]/owm['raw'][k]:.2f}")
print("round trip:")
for k in ("p50", "p99"):
    print(f"median {k}: raw {med['raw'][k]:.1f} us, comm {med['comm'][k]:.1f} us, ratio {med['comm'][k]/med['raw'][k]:.2f}")
print(json.dumps({"round_trip_median": med, "round_trip_p99_ratio": med["comm"]["p99"] / med["raw"]["p99"],
                  "one_way_median": owm, "one_way_p99_ratio": owm["comm"]["p99"] / owm["raw"]["p99"]}))
PY
