#!/bin/bash
# Integration tests of the distributed processes (phaselead-leader, -follower, -netshim), each in
# private network namespaces so no LCM packet leaves the machine. Exit 77 = skipped (ctest
# SKIP_RETURN_CODE) with the reason printed: network namespaces need root (CI runs as root).
#   distributed_integration.sh BUILD_DIR SOURCE_DIR CASE
# CASE: vs_sim | vs_sim_two_port | vs_sim_adaptive_two_port | two_hosts | three_clocks | never_joins | link_lost | bridge | lcm_logger | lcm_report | follower_killed | no_shim | hash_mismatch | bad_messages
#       | hostile_forged_force | hostile_forged_done | hostile_replay | hostile_far_future
#       | hostile_flood_shim | hostile_flood_follower | hostile_flood_leader | hostile_flood_control | netshim_killed
#       | network_outage
set -uo pipefail
BUILD="$(readlink -f "$1")"
SRC="$(readlink -f "$2")"
CASE="$3"
B="$BUILD/apps"
SCEN="$SRC/scenarios/fig19_triangular_one_port.toml"
case "$CASE" in vs_sim_two_port|vs_sim_adaptive_two_port) SCEN="$SRC/scenarios/fig19_triangular_two_port.toml" ;; esac
# Short Fig. 19 condition: 8 s, compensator on at 4 s (windows 3-4 s vs 4-5 s after a 3 s warm-up
# would be too short: use warmup 1 s so the windows are 1-4 s and 4-7 s).
ARGS=(--duration 8 --set compensator.switch_on_s=4 --set scenario.warmup_s=1 --seed 3)
# The adaptive two-port: the follower process runs the bank, the leader regenerates its mixture.
[ "$CASE" = vs_sim_adaptive_two_port ] && ARGS+=(--set compensator.predictor=adaptive)
# Tolerance of the distributed metrics vs phaselead-sim on the same scenario and seed: indices
# within 5 % of the simulator's value, before->after changes within 5 percentage points. (With
# the release grid the processes usually make the simulator's computations bit for bit; the
# tolerance absorbs messages that miss their tick under heavy load, which are counted.)
TOL=(--tolerance-pct 5 --tolerance-pp 5)
# The processes keep the simulator's message schedule only while this machine keeps the 1 kHz
# one: a message the shim releases late (a vCPU stall of a few ms) is used a tick or more later
# than in the simulator, and the delayed loop (the two-port above all) amplifies it. So a run
# that differs beyond the tolerance while some ticks used another message than the simulator's
# (phaselead-report's "schedule" line) is timing-disturbed and is run again, up to 3 attempts,
# each reported; one that differs with every message on schedule fails at once.
ATTEMPTS=3

if [ "$(id -u)" != 0 ]; then
  echo "SKIPPED: distributed integration tests need root (unshare -n / ip netns for private networks)"
  exit 77
fi
for t in leader follower netshim report keygen; do
  [ -x "$B/$t/phaselead-$t" ] || { echo "SKIPPED: $B/$t/phaselead-$t not built"; exit 77; }
done
OUT="$(mktemp -d /tmp/phaselead-dist-XXXXXX)"
NS=()
EXTRA_ARGS=()
cleanup() {
  jobs -p | xargs -r kill 2>/dev/null
  for n in "${NS[@]}"; do ip netns del "$n" 2>/dev/null; done
  if [ "${KEEP:-0}" = 0 ]; then rm -rf "$OUT"; else echo "kept $OUT"; fi
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$OUT"/*.log; do echo "--- $f"; tail -5 "$f"; done; exit 1; }
# compare_or_rerun WHAT RUN_FUNCTION REPORT_ARGS...: runs the processes (RUN_FUNCTION, non-zero
# when a process failed), then phaselead-report --compare-sim with REPORT_ARGS; reruns as above.
compare_or_rerun() {
  local what=$1 run=$2 attempt rc off
  shift 2
  for ((attempt = 1; attempt <= ATTEMPTS; ++attempt)); do
    "$run" || fail "a process failed ($what, attempt $attempt)"
    "$B/report/phaselead-report" "$SCEN" "$@" --log-dir "$OUT" --compare-sim "${TOL[@]}"; rc=$?
    [ $rc = 0 ] && return 0
    [ $rc = 10 ] || fail "phaselead-report failed with exit $rc ($what)"
    off=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["agreement"]["off_schedule_ticks"])' "$OUT/report.json") \
      || fail "no schedule count in $OUT/report.json"
    [ "$off" -gt 0 ] || fail "$what differs from phaselead-sim beyond tolerance with every message on the simulator's schedule"
    echo "attempt $attempt of $ATTEMPTS: $what differs beyond tolerance with $off ticks off the simulator's schedule (timing-disturbed)"
    for f in "$OUT"/*.log; do echo "--- $f"; tail -3 "$f"; done
  done
  fail "$what differs from phaselead-sim beyond tolerance in $ATTEMPTS timing-disturbed attempts"
}
# Authenticated links: one pre-shared session key for every process of the test (mode 0600).
"$B/keygen/phaselead-keygen" "$OUT/session.key" > /dev/null || fail "phaselead-keygen"
export PHASELEAD_KEY_FILE="$OUT/session.key"

# Runs a command in a fresh private netns (lo + multicast route).
in_netns() { unshare -n bash -c 'ip link set lo up multicast on && ip route add 224.0.0.0/4 dev lo && exec "$@"' _ "$@"; }

run_three() {  # all three processes in one private namespace; extra args for all in "$@"
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?; wait $SH; RS=$?
    echo "exit codes: leader $RL follower $RF netshim $RS"
    [ $RL = 0 ] && [ $RF = 0 ] && [ $RS = 0 ]' _ "$B" "$SCEN" "$OUT" "$@"
}

# Host A and host B: two namespaces joined by a veth pair (10.201.0.1 / .2), LCM udpm with ttl=1
# routed over the veth. Addresses exist only inside these namespaces. Sets A, Bn, URL.
two_hosts_setup() {
  A=phl_a_$$; Bn=phl_b_$$
  ip netns add $A && NS+=($A) && ip netns add $Bn && NS+=($Bn) || fail "ip netns add"
  ip link add vA_$$ type veth peer name vB_$$ || fail "veth"
  ip link set vA_$$ netns $A && ip link set vB_$$ netns $Bn
  ip -n $A addr add 10.201.0.1/24 dev vA_$$ && ip -n $Bn addr add 10.201.0.2/24 dev vB_$$
  for n in $A $Bn; do ip -n $n link set lo up; done
  ip -n $A link set vA_$$ up multicast on && ip -n $Bn link set vB_$$ up multicast on
  ip -n $A route add 224.0.0.0/4 dev vA_$$ && ip -n $Bn route add 224.0.0.0/4 dev vB_$$
  URL="udpm://239.255.76.68:7668?ttl=1"
}

# After a kill -9 and restart (follower_killed, netshim_killed; $OUT/kill_restart holds the wall
# times of the kill and the restart): the leader reached zero force within expected delay + stale
# timeout + ramp of its last follower sample, held it while stale, and was fresh again within 1 s
# of the restart. The kill on the leader's clock is estimated as the last sample's arrival (its
# time + the expected delay), which is no later than the kill: the bound is never looser.
restart_checks() {
  /usr/bin/python3 - "$OUT" <<'PY' || fail "restart checks"
import csv, json, sys
d = sys.argv[1]
j = json.load(open(f"{d}/leader_stats.json"))
t_kill, t_restart = (float(x) for x in open(f"{d}/kill_restart").read().split())
eps = [e for e in j["stale_episodes"] if e["stale_at_s"] > 1.0]  # not a start-up one
assert eps, "the leader never noticed the dead peer"
e = eps[0]
rows = list(csv.DictReader(open(f"{d}/leader.csv")))
prev = [r for r in rows if float(r["t"]) < e["stale_at_s"]][-1]
last_sample = float(prev["t"]) - float(prev["delay_f2l"])
sf = j["safety"]
allowed = sf["expected_delay_s"] + sf["stale_timeout_s"] + sf["ramp_s"] + 0.005
assert e["zero_force_at_s"] is not None and e["zero_force_at_s"] - last_sample <= allowed, "safe state too late"
z = round(e["zero_force_at_s"] * 1000)
assert e["fresh_again_at_s"] is not None, "data never flowed again after the restart"
f = round(e["fresh_again_at_s"] * 1000)
assert all(float(r["stale_gain"]) == 0.0 for r in rows if z <= int(r["tick"]) < f), "force not held at zero while stale"
restart = last_sample + sf["expected_delay_s"] + (t_restart - t_kill)
took = e["fresh_again_at_s"] - restart
print(f"RESTART: last sample {last_sample:.3f} s, zero force {e['zero_force_at_s']:.3f} s "
      f"({(e['zero_force_at_s'] - last_sample) * 1e3:.0f} ms, allowed {allowed * 1e3:.0f}), restart ~{restart:.3f} s "
      f"(dead {t_restart - t_kill:.2f} s), fresh again {e['fresh_again_at_s']:.3f} s: {took * 1e3:.0f} ms after the restart")
assert took <= 1.0, "data did not flow again within 1 s of the restart"
PY
}

case "$CASE" in
vs_sim|vs_sim_two_port|vs_sim_adaptive_two_port)
  run_vs_sim() { run_three "${ARGS[@]}"; }
  compare_or_rerun "distributed run" run_vs_sim "${ARGS[@]}"
  ;;
two_hosts)
  # Host A (leader + netshim) and host B (follower): two namespaces joined by a veth pair,
  # LCM udpm with ttl=1 routed over the veth. Addresses exist only inside these namespaces.
  two_hosts_setup
  run_two_hosts() {
    ip netns exec $A "$B/netshim/phaselead-netshim" "$SCEN" "${ARGS[@]}" --lcm-url "$URL" --log-dir "$OUT" > "$OUT/netshim.log" 2>&1 & SH=$!
    ip netns exec $Bn "$B/follower/phaselead-follower" "$SCEN" "${ARGS[@]}" --lcm-url "$URL" --log-dir "$OUT" > "$OUT/follower.log" 2>&1 & FO=$!
    ip netns exec $A "$B/leader/phaselead-leader" "$SCEN" "${ARGS[@]}" --lcm-url "$URL" --log-dir "$OUT" > "$OUT/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?; wait $SH; RS=$?
    echo "exit codes: leader $RL follower $RF netshim $RS"
    [ $RL = 0 ] && [ $RF = 0 ] && [ $RS = 0 ]
  }
  compare_or_rerun "two-host run" run_two_hosts "${ARGS[@]}"
  ;;
three_clocks)
  # Two hosts (veth), three clocks: leader +1 h, follower +0 h and 100 ppm fast (-1 h against
  # the leader), netshim +2 h and 100 ppm slow (+1 h against the leader). Time namespaces shift
  # CLOCK_MONOTONIC, --test-clock-ppm scales it. Asymmetric network: leader->follower triangular
  # 60-100 ms, follower->leader constant 80 ms. Every process must exit 0, the metrics must match
  # phaselead-sim, and each estimated offset must be within 200 us of the true one.
  unshare --fork --time --monotonic 1 true 2>/dev/null || { echo "SKIPPED: no time namespaces (kernel < 5.6?)"; exit 77; }
  two_hosts_setup
  X=("${ARGS[@]}" --set delay.follower_to_leader.profile=constant --set delay.follower_to_leader.constant_ms=80)
  run_three_clocks() {
    ip netns exec $A unshare --fork --time --monotonic 7200 "$B/netshim/phaselead-netshim" "$SCEN" "${X[@]}" --lcm-url "$URL" \
      --test-clock-ppm -100 --log-dir "$OUT" > "$OUT/netshim.log" 2>&1 & SH=$!
    ip netns exec $Bn unshare --fork --time --monotonic 0 "$B/follower/phaselead-follower" "$SCEN" "${X[@]}" --lcm-url "$URL" \
      --test-clock-ppm 100 --log-dir "$OUT" > "$OUT/follower.log" 2>&1 & FO=$!
    ip netns exec $A unshare --fork --time --monotonic 3600 "$B/leader/phaselead-leader" "$SCEN" "${X[@]}" --lcm-url "$URL" \
      --log-dir "$OUT" > "$OUT/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?; wait $SH; RS=$?
    echo "exit codes: leader $RL follower $RF netshim $RS"
    [ $RL = 0 ] && [ $RF = 0 ] && [ $RS = 0 ]
  }
  compare_or_rerun "three-clock run" run_three_clocks "${X[@]}"
  /usr/bin/python3 - "$OUT" <<'PY' || fail "clock offset estimates"
import json, sys
d = sys.argv[1]
clocks = {"leader": 3600.0, "follower": 0.0, "netshim": 7200.0}  # namespace offsets [s]
for who in ("follower", "netshim"):
    c = json.load(open(f"{d}/{who}_stats.json"))["clock"]
    tc = c["test_clock"]
    # reference - local: the namespace difference, minus what the scaled clock gained since its pivot
    truth = clocks["leader"] - clocks[who] - (tc["rate"] - 1.0) * tc["seconds_since_pivot"]
    err_us = (c["offset_s"] - truth) * 1e6
    print(f"{who}: offset {c['offset_s']:+.6f} s, true {truth:+.6f} s, error {err_us:+.1f} us, "
          f"uncertainty +-{c['uncertainty_us']:.0f} us, skew {c['skew_ppm']:+.1f} ppm, "
          f"{c['samples']['accepted']} of {c['responses']} samples")
    # The goal is 200 us (measured: bench/clock_sync_accuracy.sh); on a loaded machine the bound
    # that must hold is the reported one, half the best round trip (+ 50 us of extrapolation).
    assert abs(err_us) < max(200.0, c["uncertainty_us"] + 50.0), f"{who}: offset error {err_us:.0f} us"
    assert abs(c["skew_ppm"] - (1.0 - tc["rate"]) * 1e6) < 20, f"{who}: skew {c['skew_ppm']} ppm"
# The leader's delay estimate of the follower's data (constant 80 ms in the shim) after 1 s: the
# filtered per-message delay (comm-thread receive - source time on the session clock, median of
# 64) within 0.5 ms at p99; the tick-based delay the one-port uses is printed beside it.
import csv
rows = [r for r in csv.DictReader(open(f"{d}/leader.csv")) if float(r["t"]) >= 1.0 and float(r["delay_f2l_meas_filtered"]) >= 0]
est = sorted(abs(float(r["delay_f2l_meas_filtered"]) - 0.080) for r in rows)
meas = sorted(float(r["delay_f2l_meas"]) - 0.080 for r in rows)
tick = sorted(abs(float(r["delay_f2l"]) - 0.080) for r in rows)
q = lambda v, p: v[min(len(v) - 1, int(p * len(v)))]
print(f"leader delay vs the shim's 80 ms: filtered estimate p99 error {q(est, 0.99)*1e3:.3f} ms; per-message "
      f"median {q(meas, 0.5)*1e3:+.3f} ms, p99 {q(meas, 0.99)*1e3:+.3f} ms; tick-based p99 {q(tick, 0.99)*1e3:.3f} ms "
      f"over {len(rows)} ticks")
# The 0.5 ms goal is measured by bench/clock_sync_accuracy.sh; this shared, loaded machine wakes
# comm threads late by up to a tick now and then, so the test holds the estimate to 2 ticks: a
# wrong clock mapping would be off by the clocks' difference (hours) or drift with the skew.
# What the shim itself delivered late in this run (its own wake-ups, reported in its stats) is
# real delay the leader measures, not an estimation error: the bounds add it (p50, p99).
late = json.load(open(f"{d}/netshim_stats.json"))["lateness_us"]
print(f"shim lateness this run: p50 {late['p50']:.0f} us, p99 {late['p99']:.0f} us; filtered estimate median error "
      f"{q(est, 0.5)*1e3:.3f} ms")
assert len(rows) > 1000, f"only {len(rows)} ticks with a delay estimate"
assert q(est, 0.5) < 0.5e-3 + late["p50"] * 1e-6, "delay estimate off by more than 0.5 ms (median)"
assert q(est, 0.99) < 2e-3 + late["p99"] * 1e-6, "delay estimate off by more than 2 ms (p99)"
# Link health: 10 Hz samples with offsets, and (almost) every expected message received.
for who in ("leader", "follower"):
    l = json.load(open(f"{d}/{who}_stats.json"))["link"]
    print(f"{who}: received {l['received']} of {l['expected']} expected, {len(l['samples_10hz'])} samples at 10 Hz, "
          f"stale episodes {l['stale_episodes']}")
    assert len(l["samples_10hz"]) >= 50 and l["success_rate"] > 0.95 and not l["lost"]
PY
  ;;
never_joins)
  # A peer that never joins: each side alone must give up within its wait timeout, exit 3 and
  # say why in one line.
  in_netns bash -c '
    B=$1; S=$2; D=$3
    t0=$(date +%s.%N)
    "$B/leader/phaselead-leader" "$S" --duration 2 --wait-timeout 2 --log-dir "$D/l" > "$D/leader.log" 2>&1; RL=$?
    t1=$(date +%s.%N)
    "$B/follower/phaselead-follower" "$S" --duration 2 --wait-timeout 2 --log-dir "$D/f" > "$D/follower.log" 2>&1; RF=$?
    t2=$(date +%s.%N)
    echo "exit codes: leader $RL follower $RF"; tail -1 "$D/leader.log"; tail -1 "$D/follower.log"
    # each gave up at its 2 s wait (start-up and a loaded machine: allow 3 s more, not the 2 s run)
    slow=$(echo "$t0 $t1 $t2" | awk "{print (\$2-\$1 > 5 || \$3-\$2 > 5)}")
    echo "gave up after $(echo "$t0 $t1" | awk "{printf \"%.2f\", \$2-\$1}") s (leader), $(echo "$t1 $t2" | awk "{printf \"%.2f\", \$2-\$1}") s (follower)"
    [ "$slow" = 0 ] &&
    [ $RL = 3 ] && [ $RF = 3 ] && tail -1 "$D/leader.log" | grep -q "no follower" && tail -1 "$D/follower.log" | grep -q "leader never joined"' _ "$B" "$SCEN" "$OUT" \
    || fail "a lonely station did not exit 3 with its reason"
  ;;
link_lost)
  # (1) Data flows, then the netshim dies at ~2.5 s: both stations must stop --link-timeout
  # (1 s) after their peer's data stopped, with exit 5 and the reason -- not hold on stale
  # input until their 20 s are over.
  in_netns bash -c '
    B=$1; S=$2; D=$3
    "$B/netshim/phaselead-netshim" "$S" --duration 20 --log-dir "$D/n" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" --duration 20 --link-timeout 1 --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" --duration 20 --link-timeout 1 --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
    sleep 3; kill -9 $SH
    wait $LE; RL=$?; wait $FO; RF=$?
    echo "exit codes: leader $RL follower $RF"; tail -1 "$D/leader.log"; tail -1 "$D/follower.log"
    [ $RL = 5 ] && [ $RF = 5 ] && tail -1 "$D/leader.log" | grep -q "STOPPED: link lost: no data from the peer"' _ "$B" "$SCEN" "$OUT" \
    || fail "stations that lost their link did not stop with exit 5"
  /usr/bin/python3 - "$OUT" <<'PY' || fail "link statistics"
import json, sys
for who in ("leader", "follower"):
    j = json.load(open(f"{sys.argv[1]}/{who}_stats.json"))
    l = j["link"]
    last_rx = max(s["t_s"] for s in l["samples_10hz"] if s["silent_s"] < 0.2)
    print(f"{who}: {j['abort_reason']}; ran {j['ticks_logged']} ticks, received {l['received']}, "
          f"data last seen ~{last_rx:.1f} s, stopped at {j['ticks_logged'] / 1000:.2f} s")
    # (the follower may hear the leader abort before its own supervision fires: same exit 5)
    assert (l["lost"] or j.get("leader_aborted")) and l["received"] > 500, "the link never worked or was not declared lost"
    # stopped about 1 s after the data stopped: the 10 Hz supervision adds <= 0.1 s, the loop's
    # stop and scheduling on a loaded machine some more; 20 s would mean no supervision at all
    assert j["ticks_logged"] < (last_rx + 1.0 + 2.0) * 1000, "stopped too late after the link was lost"
PY
  # (2) The stations find each other but no data ever gets through (no netshim: nothing is
  # republished on the delayed channels): both stop after --link-timeout, exit 7 (no data).
  # (3) The follower waits longer (--link-timeout 30): the leader gives up first and aborts the
  # session; the follower, which never got data either, must not call that a clean end (0).
  in_netns bash -c '
    B=$1; S=$2; D=$3
    "$B/follower/phaselead-follower" "$S" --duration 20 --link-timeout 1 --log-dir "$D/f1" > "$D/follower1.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" --duration 20 --link-timeout 1 --log-dir "$D/l1" > "$D/leader1.log" 2>&1; RL=$?
    wait $FO; RF=$?
    "$B/follower/phaselead-follower" "$S" --duration 20 --link-timeout 30 --log-dir "$D/f2" > "$D/follower2.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" --duration 20 --link-timeout 1 --log-dir "$D/l2" > "$D/leader2.log" 2>&1; RL2=$?
    wait $FO; RF2=$?
    echo "no data: exit codes leader $RL follower $RF; follower with the longer timeout: leader $RL2 follower $RF2"
    tail -1 "$D/leader1.log"; tail -1 "$D/follower2.log"
    [ $RL = 7 ] && [ $RF = 7 ] && [ $RL2 = 7 ] && [ $RF2 = 7 ] &&
      tail -1 "$D/leader1.log" | grep -q "STOPPED: no data from the peer for" &&
      tail -1 "$D/follower2.log" | grep -q "the leader aborted the session and no data"' _ "$B" "$SCEN" "$OUT" \
    || fail "stations without any data did not stop with exit 7 and their reason"
  ;;
bridge)
  # Two sites that share no multicast route: namespaces joined by a veth with unicast addresses
  # only; each site's LCM stays on its own loopback (ttl=0). One netshim endpoint per site
  # carries the channels over UDP and applies its incoming direction's delay model. Three
  # clocks again (leader site +1 h, follower 0 h, follower-site endpoint +2 h).
  unshare --fork --time --monotonic 1 true 2>/dev/null || { echo "SKIPPED: no time namespaces"; exit 77; }
  A=phl_a_$$; Bn=phl_b_$$
  ip netns add $A && NS+=($A) && ip netns add $Bn && NS+=($Bn) || fail "ip netns add"
  ip link add vA_$$ type veth peer name vB_$$ || fail "veth"
  ip link set vA_$$ netns $A && ip link set vB_$$ netns $Bn
  ip -n $A addr add 10.202.0.1/24 dev vA_$$ && ip -n $Bn addr add 10.202.0.2/24 dev vB_$$
  for n in $A $Bn; do ip -n $n link set lo up multicast on && ip -n $n route add 224.0.0.0/4 dev lo; done
  ip -n $A link set vA_$$ up && ip -n $Bn link set vB_$$ up
  run_bridged() {
    ip netns exec $A unshare --fork --time --monotonic 3600 "$B/netshim/phaselead-netshim" "$SCEN" "${ARGS[@]}" --site leader \
      --bridge-listen 10.202.0.1:7790 --bridge-peer 10.202.0.2:7790 --log-dir "$OUT/a" > "$OUT/netshim_a.log" 2>&1 & SA=$!
    ip netns exec $Bn unshare --fork --time --monotonic 7200 "$B/netshim/phaselead-netshim" "$SCEN" "${ARGS[@]}" --site follower \
      --bridge-listen 10.202.0.2:7790 --bridge-peer 10.202.0.1:7790 --log-dir "$OUT/b" > "$OUT/netshim_b.log" 2>&1 & SB=$!
    ip netns exec $Bn "$B/follower/phaselead-follower" "$SCEN" "${ARGS[@]}" --log-dir "$OUT" > "$OUT/follower.log" 2>&1 & FO=$!
    ip netns exec $A unshare --fork --time --monotonic 3600 "$B/leader/phaselead-leader" "$SCEN" "${ARGS[@]}" --log-dir "$OUT" > "$OUT/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?; wait $SA; RA=$?; wait $SB; RB=$?
    echo "exit codes: leader $RL follower $RF endpoints $RA $RB"
    [ $RL = 0 ] && [ $RF = 0 ] && [ $RA = 0 ] && [ $RB = 0 ]
  }
  compare_or_rerun "bridged run" run_bridged "${ARGS[@]}"
  ip netns exec $A ip route show | grep -q "224.0.0.0/4 dev lo" || fail "multicast route not on lo only"
  /usr/bin/python3 - "$OUT" <<'PY' || fail "bridge statistics"
import json, sys
d = sys.argv[1]
for e in ("a", "b"):
    j = json.load(open(f"{d}/{e}/netshim_stats.json"))
    br = j["bridge"]
    print(f"endpoint {e} ({br['site']}): sent {br['sent']} received {br['received']} echoes suppressed {br['echoes_suppressed']}; "
          f"L->F forwarded {j['leader_to_follower']['forwarded']}, F->L forwarded {j['follower_to_leader']['forwarded']}")
    assert br["sent"] > 1000 and br["received"] > 1000 and br["malformed"] == 0
PY
  ;;
lcm_logger)
  # One lcm-logger on --lcm-url records every channel only with --lcm-groups shared.
  command -v lcm-logger >/dev/null || { echo "SKIPPED: lcm-logger not installed"; exit 77; }
  DEC="$BUILD/tests/test_tools_lcm_log"
  [ -x "$DEC" ] || { echo "SKIPPED: $DEC not built"; exit 77; }
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    lcm-logger --quiet "$D/run.lcmlog" > "$D/logger.log" 2>&1 & LG=$!
    sleep 0.3
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1; RL=$?
    wait $FO; wait $SH; kill -INT $LG; wait $LG; exit $RL' _ "$B" "$SCEN" "$OUT" --duration 3 --seed 3 --lcm-groups shared || fail "run failed"
  PHASELEAD_LCM_LOG="$OUT/run.lcmlog" "$DEC" || fail "the lcm-logger log does not decode with the generated types"
  ;;
lcm_report)
  # phaselead-report from an lcm-logger recording of a run gives the same table as from its CSV logs.
  command -v lcm-logger >/dev/null || { echo "SKIPPED: lcm-logger not installed"; exit 77; }
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    lcm-logger --quiet "$D/run.lcmlog" > "$D/logger.log" 2>&1 & LG=$!
    sleep 0.3
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?; wait $SH; sleep 0.2; kill -INT $LG; wait $LG
    [ $RL = 0 ] && [ $RF = 0 ]' _ "$B" "$SCEN" "$OUT" "${ARGS[@]}" || fail "run failed"
  R="$B/report/phaselead-report"
  "$R" "$SCEN" "${ARGS[@]}" --log-dir "$OUT" > "$OUT/table_csv.txt" || fail "report from the CSV logs"
  mkdir -p "$OUT/from_lcm"
  "$R" "$SCEN" "${ARGS[@]}" --lcm-log "$OUT/run.lcmlog" --log-dir "$OUT/from_lcm" > "$OUT/table_lcm.txt" || fail "report from the LCM log"
  cat "$OUT/table_lcm.txt"
  grep -q "force error index, after" "$OUT/table_lcm.txt" || fail "no table from the LCM log"
  diff "$OUT/table_csv.txt" "$OUT/table_lcm.txt" || fail "the table from the LCM log differs from the CSV one"
  cmp "$OUT/distributed_samples.csv" "$OUT/from_lcm/distributed_samples.csv" || fail "joined samples differ"
  /usr/bin/python3 - "$OUT/report.json" "$OUT/from_lcm/report.json" <<'PY' || fail "report.json differs"
import json, sys
a, b = (json.load(open(p))["distributed"] for p in sys.argv[1:])
assert a == b, (a, b)
print("report.json 'distributed' identical:", len(a), "entries")
PY
  # A recording of another configuration is refused with the reason.
  "$R" "$SCEN" --duration 8 --seed 4 --lcm-log "$OUT/run.lcmlog" --log-dir "$OUT/from_lcm" > "$OUT/wrong.txt" 2>&1 \
    && fail "a mismatched recording was accepted"
  grep -q "configuration hash" "$OUT/wrong.txt" || { cat "$OUT/wrong.txt"; fail "no reason for the mismatch"; }
  # Read with another key, no log event verifies: refused, with the reason.
  "$B/keygen/phaselead-keygen" "$OUT/other.key" > /dev/null || fail "phaselead-keygen"
  PHASELEAD_KEY_FILE="$OUT/other.key" "$R" "$SCEN" "${ARGS[@]}" --lcm-log "$OUT/run.lcmlog" --log-dir "$OUT/from_lcm" \
    > "$OUT/otherkey.txt" 2>&1 && fail "a recording was read with the wrong key"
  grep -q "failed authentication" "$OUT/otherkey.txt" || { cat "$OUT/otherkey.txt"; fail "no reason for the wrong key"; }
  # Without --key or --insecure the recording is not read at all.
  env -u PHASELEAD_KEY_FILE "$R" "$SCEN" "${ARGS[@]}" --lcm-log "$OUT/run.lcmlog" --log-dir "$OUT/from_lcm" \
    > "$OUT/nokey.txt" 2>&1 && fail "a recording was read without a key"
  grep -q "insecure" "$OUT/nokey.txt" || { cat "$OUT/nokey.txt"; fail "no reason for the missing key"; }
  ;;
follower_killed)
  # Kill -9 the follower at ~3 s: the leader must reach its zero-force safe state within
  # expected delay + stale timeout + ramp of the last follower sample, say so, finish its run
  # and exit 0. A new follower then re-joins the session (resynchronisation) and the leader
  # leaves the safe state.
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D/f1" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
    sleep 4.0; kill -9 $FO; t0=$(date +%s.%N); wait $FO 2>/dev/null
    sleep 1.5
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D/f2" > "$D/follower2.log" 2>&1 & F2=$!
    echo "$t0 $(date +%s.%N)" > "$D/kill_restart"
    wait $LE; RL=$?; wait $F2; RF=$?; wait $SH
    echo "exit codes: leader $RL restarted follower $RF"
    [ $RL = 0 ] && [ $RF = 0 ]' _ "$B" "$SCEN" "$OUT" --duration 9 --seed 3 || fail "leader or restarted follower failed"
  /usr/bin/python3 - "$OUT" <<'PY' || fail "safe-state checks"
import csv, json, sys
d = sys.argv[1]
j = json.load(open(f"{d}/leader_stats.json"))
eps = [e for e in j["stale_episodes"] if e["stale_at_s"] > 1.0]  # not a start-up one (a loaded machine)
print("stale episodes:", j["stale_episodes"])
assert len(eps) >= 1, "the leader never noticed the dead follower"
e = eps[0]
assert e["zero_force_at_s"] is not None, "the leader never reached zero reflected force"
rows = list(csv.DictReader(open(f"{d}/leader.csv")))
t_stale = e["stale_at_s"]
# the newest follower sample when the input went stale: t - measured delay of the tick before
prev = [r for r in rows if float(r["t"]) < t_stale][-1]
last_sample = float(prev["t"]) - float(prev["delay_f2l"])
sf = j["safety"]
allowed = sf["expected_delay_s"] + sf["stale_timeout_s"] + sf["ramp_s"] + 0.005  # + 5 ms
took = e["zero_force_at_s"] - last_sample
print(f"last follower sample at {last_sample:.3f} s, stale at {t_stale:.3f} s, zero force at {e['zero_force_at_s']:.3f} s: {took*1e3:.0f} ms (allowed {allowed*1e3:.0f} ms)")
assert took <= allowed, "safe state too late"
# compare tick indices, not printed times (t is logged with 3 decimals)
z = round(e["zero_force_at_s"] * 1000)
f = round(e["fresh_again_at_s"] * 1000) if e["fresh_again_at_s"] is not None else 1 << 60
on = [r for r in rows if z <= int(r["tick"]) < f]
assert all(float(r["stale_gain"]) == 0.0 for r in on), "reflected force not held at zero while stale"
assert e["fresh_again_at_s"] is not None, "the restarted follower was not resynchronised"
f2 = json.load(open(f"{d}/f2/follower_stats.json"))
print(f"restarted follower joined at tick {f2['first_tick']}; leader fresh again at {e['fresh_again_at_s']:.3f} s")
assert f2["first_tick"] > 0
PY
  restart_checks
  ;;
netshim_killed)
  # Kill -9 the netshim at ~4 s and start a new one 1.5 s later: the leader ramps to zero within
  # its stale limit and holds it, and authenticated data flows again within 1 s of the restart
  # with no manual step (the new shim re-joins the session and re-estimates its clock).
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D/n1" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
    sleep 4.0; kill -9 $SH; t0=$(date +%s.%N); wait $SH 2>/dev/null
    sleep 1.5
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D/n2" > "$D/netshim2.log" 2>&1 & S2=$!
    echo "$t0 $(date +%s.%N)" > "$D/kill_restart"
    wait $LE; RL=$?; wait $FO; RF=$?; wait $S2; RS=$?
    echo "exit codes: leader $RL follower $RF restarted netshim $RS"
    [ $RL = 0 ] && [ $RF = 0 ] && [ $RS = 0 ]' _ "$B" "$SCEN" "$OUT" --duration 9 --seed 3 || fail "a process failed around the netshim restart"
  restart_checks
  ;;
network_outage)
  # The netshim drops every data message sent in 4.0-6.0 s (a 2 s network outage, both
  # directions): the leader ramps the force to zero within its stale limit and holds it, data
  # flows again within 1 s of the outage's end with no manual step, every process exits 0 (an
  # outage is not an attack), and the shim's statistics name the outage and what it dropped.
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    "$B/netshim/phaselead-netshim" "$S" "$@" --outage 4.0 2.0 --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?; wait $SH; RS=$?
    echo "exit codes: leader $RL follower $RF netshim $RS"; grep "outage" "$D/netshim.log"
    [ $RL = 0 ] && [ $RF = 0 ] && [ $RS = 0 ]' _ "$B" "$SCEN" "$OUT" --duration 9 --seed 3 || fail "a process failed around the outage"
  grep "stale input at" "$OUT/leader.log" || fail "the leader's report does not name the stale episode"
  echo "0 2.0" > "$OUT/kill_restart"  # restart_checks reads the dead time: the outage's length
  restart_checks
  /usr/bin/python3 - "$OUT" <<'PY' || fail "outage statistics"
import json, sys
N = json.load(open(f"{sys.argv[1]}/netshim_stats.json"))
o = N["outage"]
print("netshim outage", o, "dropped", {d: N[d]["outage"] for d in ("leader_to_follower", "follower_to_leader")})
assert o == {"start_s": 4.0, "duration_s": 2.0}
for d in ("leader_to_follower", "follower_to_leader"):
    assert 1990 <= N[d]["outage"] <= 2010, f"{d}: {N[d]['outage']} messages dropped in a 2 s outage at 1 kHz"
PY
  ;;
no_shim)
  # Leader and follower without the netshim: the handshake works (SESSION is never delayed) but
  # no data message arrives. Both must say so and exit 7 (was: exit 0 with logs of nothing).
  in_netns bash -c '
    B=$1; S=$2; D=$3
    "$B/follower/phaselead-follower" "$S" --duration 1.5 --wait-timeout 5 --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" --duration 1.5 --wait-timeout 5 --log-dir "$D" > "$D/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?
    echo "exit codes: leader $RL follower $RF"
    [ $RL = 7 ] && [ $RF = 7 ] && grep -q "no data message received" "$D/leader.log" &&
      grep -q "\"no_data\": true" "$D/leader_stats.json"' _ "$B" "$SCEN" "$OUT" || fail "a run without data was not reported"
  ;;
hash_mismatch)
  # Same scenario, different xi: the configuration hashes differ and both refuse to run (exit 3).
  in_netns bash -c '
    B=$1; S=$2; D=$3
    "$B/follower/phaselead-follower" "$S" --duration 2 --set compensator.xi=1.0 --wait-timeout 5 --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" --duration 2 --wait-timeout 5 --log-dir "$D" > "$D/leader.log" 2>&1; RL=$?
    wait $FO; RF=$?
    echo "exit codes: leader $RL follower $RF"; cat "$D/leader.log"
    [ $RL = 3 ] && [ $RF = 3 ] && grep -q "refusing to run together" "$D/leader.log"' _ "$B" "$SCEN" "$OUT" || fail "mismatched processes did not refuse"
  ;;
bad_messages)
  # A rogue publisher floods the leader's delayed force channel with bad messages during a run:
  # all are rejected by reason and counted, none applied; the run still equals the simulator.
  # Run --insecure, so the unsigned junk reaches the content checks (with a key every one of them
  # would be rejected as unauthenticated first: see the hostile_* cases).
  INJ="$B/latency/phaselead-latency"
  [ -x "$INJ" ] || { echo "SKIPPED: $INJ not built"; exit 77; }
  unset PHASELEAD_KEY_FILE
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
    sleep 2; "$B/latency/phaselead-latency" inject --channel PHASELEAD_FOLLOWER_FORCE_DELAYED > "$D/inject.log" 2>&1
    wait $LE; RL=$?; wait $FO; wait $SH; exit $RL' _ "$B" "$SCEN" "$OUT" "${ARGS[@]}" --insecure || fail "run failed"
  for p in leader follower netshim; do
    grep -q "INSECURE" "$OUT/$p.log" || fail "phaselead-$p did not announce --insecure"
  done
  /usr/bin/python3 - "$OUT" <<'PY' || fail "rejection counters"
import json, sys
c = json.load(open(f"{sys.argv[1]}/leader_stats.json"))["channels"]["PHASELEAD_FOLLOWER_FORCE_DELAYED"]
print(c)
for k in ("decode_failed", "wrong_size", "wrong_hash", "non_finite", "out_of_range", "future_time", "seq_backwards", "stale_instance"):
    assert c[k] >= 1, f"no {k} rejection counted"
PY
  "$B/report/phaselead-report" "$SCEN" "${ARGS[@]}" --log-dir "$OUT" --compare-sim "${TOL[@]}" || fail "bad messages changed the run"
  ;;
hostile_forged_force|hostile_forged_done|hostile_far_future|hostile_flood_*)
  # A fourth process without the session key attacks a run (tests/hostile_publisher.cpp). The
  # run must equal the simulator as an unattacked one does, and the counters must name the attack.
  HP="$BUILD/tests/hostile_publisher"
  [ -x "$HP" ] || { echo "SKIPPED: $HP not built"; exit 77; }
  SHIM_EXIT=(--exit-after-leader 1)
  case "$CASE" in
  hostile_forged_force) ATTACK=(forge-force --channel PHASELEAD_FOLLOWER_FORCE_DELAYED --newtons 30 --seconds 3 --rate 1000) ;;
  hostile_forged_done) ATTACK=(forge-done --count 3) ;;
  hostile_far_future)
    # Without a key (--insecure) unsigned packets reach the shim's time window: 25 s and 1000 s ahead.
    unset PHASELEAD_KEY_FILE; EXTRA_ARGS=(--insecure); SHIM_EXIT=(--exit-after-leader 0)
    ATTACK=(far-future --channel PHASELEAD_LEADER_STATE --ahead-s 25 --ahead-s 1000) ;;
  # Junk at 50 000 packets/s for 5 s (2-7 s of the 8 s run) on a port that a process consumes:
  # the shim's input from the follower, the follower's, the leader's, and the control group that
  # every process consumes. Every real message must still get through (<= 0.1 % lost) and the
  # run must equal the simulator's; the flooded processes count the junk and raise the alarm.
  hostile_flood_*)
    case "$CASE" in
    hostile_flood_shim) FLOODED=PHASELEAD_FOLLOWER_FORCE ;;
    hostile_flood_follower) FLOODED=PHASELEAD_LEADER_STATE_DELAYED ;;
    hostile_flood_leader) FLOODED=PHASELEAD_FOLLOWER_FORCE_DELAYED ;;
    hostile_flood_control) FLOODED=PHASELEAD_SESSION ;;
    *) echo "unknown case $CASE"; exit 2 ;;
    esac
    echo "$FLOODED $(( ${FLOOD_RATE:-50000} * 5 ))" > "$OUT/flood"
    # 12 s, so a flood that a loaded machine sends slower than planned still ends inside the run.
    ARGS[1]=12
    ATTACK=(flood --channel "$FLOODED" --rate "${FLOOD_RATE:-50000}" --seconds 5) ;;
  esac
  in_netns bash -c '
    B=$1; S=$2; D=$3; HP=$4; NA=$5; shift 5; A=("${@:1:$NA}"); shift $NA
    NX=$1; shift; X=("${@:1:$NX}"); shift $NX
    "$B/netshim/phaselead-netshim" "$S" "$@" "${X[@]}" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
    sleep 2; "$HP" "${A[@]}" > "$D/attack.log" 2>&1 || echo "attack failed: $(cat "$D/attack.log")"
    wait $LE; RL=$?; wait $FO; RF=$?
    if [ "${X[0]}" = "--exit-after-leader" ] && [ "${X[1]}" = 0 ]; then
      sleep 0.5; kill -TERM $SH   # the shim must honour SIGTERM whatever it was sent
      for i in $(seq 50); do kill -0 $SH 2>/dev/null || break; sleep 0.1; done
      kill -0 $SH 2>/dev/null && { echo "netshim ignored SIGTERM"; kill -9 $SH; }
    fi
    wait $SH; RS=$?
    cat /proc/net/snmp > "$D/udp_snmp"   # this namespace'"'"'s UDP counters (kernel drops)
    echo "$RL $RF $RS" > "$D/exit_codes"; cat "$D/attack.log"
    echo "exit codes: leader $RL follower $RF netshim $RS"' _ "$B" "$SCEN" "$OUT" "$HP" ${#ATTACK[@]} "${ATTACK[@]}" \
      ${#SHIM_EXIT[@]} "${SHIM_EXIT[@]}" "${ARGS[@]}" "${EXTRA_ARGS[@]}" || fail "run failed"
  /usr/bin/python3 - "$OUT" "$CASE" <<'PY' || fail "attack not contained or not counted"
import csv, json, sys
d, case = sys.argv[1:]
rl, rf, rs = (int(x) for x in open(f"{d}/exit_codes").read().split())
L = json.load(open(f"{d}/leader_stats.json")); F = json.load(open(f"{d}/follower_stats.json"))
N = json.load(open(f"{d}/netshim_stats.json"))
ch = lambda j, c: j["channels"]["PHASELEAD_" + c]
rows = list(csv.DictReader(open(f"{d}/leader.csv")))
print("exit codes", rl, rf, rs, "| leader stale episodes", L["stale_episodes"])
assert not L["stale_episodes"], "the leader went stale: real follower input was lost"
assert all(float(r["f_received"]) != 30.0 for r in rows), "a forged 30 N force was received"
if case == "hostile_forged_force":
    c = ch(L, "FOLLOWER_FORCE_DELAYED"); print(c)
    assert c["bad_tag"] == 1500 and c["unauthenticated"] == 1500, "forgeries not all counted by reason"
    assert c["accepted"] >= 0.99 * L["ticks_logged"], "the real follower was locked out"
    assert rl == 9 and rf == 0 and rs == 0, "only the attacked leader raises the alarm (exit 9)"
elif case == "hostile_forged_done":
    for name, j in (("leader", L), ("follower", F), ("netshim", N)):
        c = ch(j, "SESSION"); print(name, "SESSION", c)
        assert c["bad_tag"] == 3, f"{name}: forged STATE_DONE not counted"
    assert F["ticks_logged"] >= 0.99 * L["ticks_logged"], "the follower stopped early"
    assert rl == 9 and rf == 9 and rs == 9, "every process raises the alarm (exit 9)"
elif case == "hostile_far_future":
    c = ch(N, "LEADER_STATE"); print("netshim LEADER_STATE", c)
    assert c["future_time"] == 2, "the far-future packets were not rejected by the shim"
    assert N["leader_to_follower"]["rejected"] == 2
    assert F["station"]["stale_ticks"] == 0, "the follower went stale (blocked FIFO direction)"
    assert rl == 0 and rf == 0 and rs == 0, "an insecure run without alarms exits 0 (the shim on SIGTERM too)"
elif case.startswith("hostile_flood_"):
    flooded, packets = open(f"{d}/flood").read().split()
    name = flooded[len("PHASELEAD_"):]
    procs = {"leader": (L, rl), "follower": (F, rf), "netshim": (N, rs)}
    consumers = [p for p, (j, _) in procs.items() if flooded in j["channels"]]
    snmp = [l.split() for l in open(f"{d}/udp_snmp") if l.startswith("Udp:")]
    udp = dict(zip(snmp[0][1:], (int(x) for x in snmp[1][1:])))
    for p, (j, code) in procs.items():
        junk = sum(c["unauthenticated"] + c["unknown_key"] + c["bad_tag"] + c["decode_failed"] for c in j["channels"].values())
        groups = [(g["url"].split("?")[0], g["recv_buf_bytes"], g.get("datagrams"), g.get("other_channel")) for g in j["lcm_groups"]]
        print(f"{p}: junk counted {junk}; groups (url, SO_RCVBUF, datagrams read, other channels) {groups}; exit {code}")
        if p in consumers:
            assert junk >= int(packets), f"{p} consumes {flooded} but counted {junk} of {packets} junk packets"
            assert code == 9, f"{p} was flooded and did not raise the alarm (exit 9)"
        else:
            assert junk == 0, f"{p} received junk sent to a port it does not consume"
            assert code == 0, f"{p} was not flooded but exited {code}"
    assert consumers, f"nobody consumes {flooded}"
    # Nothing of the junk was accepted: every accepted message is one of the real senders'.
    assert ch(N, "FOLLOWER_FORCE")["accepted"] <= F["ticks_logged"] + 1, "junk accepted by the netshim"
    assert ch(F, "LEADER_STATE_DELAYED")["accepted"] <= N["leader_to_follower"]["forwarded"] + 1, "junk accepted by the follower"
    assert ch(L, "FOLLOWER_FORCE_DELAYED")["accepted"] <= N["follower_to_leader"]["forwarded"] + 1, "junk accepted by the leader"
    ticks = L["ticks_logged"]
    lost = {"leader from the shim": ch(L, "FOLLOWER_FORCE_DELAYED")["missing"] - N["follower_to_leader"]["lost_by_model"],
            "follower from the shim": ch(F, "LEADER_STATE_DELAYED")["missing"] - N["leader_to_follower"]["lost_by_model"],
            "netshim from the leader": N["leader_to_follower"]["missing"],
            "netshim from the follower": N["follower_to_leader"]["missing"]}
    print(f"LOSS under a flood of {name} ({', '.join(consumers)}): "
          + ", ".join(f"{k} {v}" for k, v in lost.items())
          + f" of {ticks} ticks (limit {ticks // 1000}, 0.1 %); kernel receive-buffer drops {udp['RcvbufErrors']}")
    for what, n in lost.items():
        assert n <= ticks // 1000, f"{what}: {n} real messages lost (> 0.1 %)"
print("contained and counted:", case)
PY
  "$B/report/phaselead-report" "$SCEN" "${ARGS[@]}" --log-dir "$OUT" --compare-sim "${TOL[@]}" || fail "the attack changed the run"
  ;;
hostile_replay)
  # Run 1 is recorded with lcm-logger; its capture is played back into run 2 (same key, same
  # configuration): every replayed message is authentic but old and of other instances. One
  # logger and one player on --lcm-url carry every channel with --lcm-groups shared.
  command -v lcm-logger >/dev/null && command -v lcm-logplayer >/dev/null || { echo "SKIPPED: lcm-logger/lcm-logplayer not installed"; exit 77; }
  mkdir -p "$OUT/run1"
  in_netns bash -c '
    B=$1; S=$2; D=$3; shift 3
    lcm-logger --quiet "$D/run1.lcmlog" > "$D/logger.log" 2>&1 & LG=$!
    sleep 0.3
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D/run1" > "$D/run1/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D/run1" > "$D/run1/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D/run1" > "$D/run1/leader.log" 2>&1; RL=$?
    wait $FO; wait $SH; kill -INT $LG; wait $LG
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$D" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$D" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
    sleep 1.5; lcm-logplayer "$D/run1.lcmlog" > "$D/player.log" 2>&1
    wait $LE; RL=$?; wait $FO; RF=$?; wait $SH; RS=$?
    echo "$RL $RF $RS" > "$D/exit_codes"; echo "exit codes: leader $RL follower $RF netshim $RS"' _ "$B" "$SCEN" "$OUT" "${ARGS[@]}" --lcm-groups shared || fail "run failed"
  /usr/bin/python3 - "$OUT" <<'PY' || fail "replay not contained or not counted"
import json, sys
d = sys.argv[1]
rl, rf, rs = (int(x) for x in open(f"{d}/exit_codes").read().split())
L = json.load(open(f"{d}/leader_stats.json")); F = json.load(open(f"{d}/follower_stats.json"))
N = json.load(open(f"{d}/netshim_stats.json"))
def alarms(j):
    return {c: {k: v for k, v in x.items() if k in ("replayed", "unbound_instance", "outside_window", "stale_instance") and v}
            for c, x in j["channels"].items()}
for name, j in (("leader", L), ("follower", F), ("netshim", N)):
    print(name, alarms(j))
assert not L["stale_episodes"], "the replay made the leader stale"
assert N["channels"]["PHASELEAD_SESSION"]["outside_window"] > 0, "old SESSION messages re-timed the shim"
old = lambda c: c["outside_window"] + c["unbound_instance"]
assert old(N["channels"]["PHASELEAD_LEADER_STATE"]) > 0 and old(N["channels"]["PHASELEAD_FOLLOWER_FORCE"]) > 0, "old data not named by the shim"
for d_, c_ in (("leader_to_follower", "LEADER_STATE"), ("follower_to_leader", "FOLLOWER_FORCE")):
    assert N[d_]["forwarded"] <= N["channels"]["PHASELEAD_" + c_]["accepted"], "old data was forwarded"
assert L["channels"]["PHASELEAD_FOLLOWER_FORCE_DELAYED"]["unbound_instance"] > 0, "old follower data not named"
assert F["channels"]["PHASELEAD_LEADER_STATE_DELAYED"]["unbound_instance"] > 0, "old leader data not named"
assert rl == 9 and rf == 9 and rs == 9, "every process raises the alarm (exit 9) and the shim exits"
print("replay contained and counted")
PY
  "$B/report/phaselead-report" "$SCEN" "${ARGS[@]}" --log-dir "$OUT" --compare-sim "${TOL[@]}" || fail "the replay changed the run"
  ;;
*) echo "unknown case $CASE"; exit 2 ;;
esac
echo "PASS: $CASE"
