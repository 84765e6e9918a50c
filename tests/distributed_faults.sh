#!/bin/bash
# Fault tests of the distributed processes: peers that never join, lost links, kill -9 and restart of
# the follower or the netshim, a network outage, a missing shim, mismatched configurations; each in
# private network namespaces so no LCM packet leaves the machine (tests/distributed_common.sh). Exit
# 77 = skipped (ctest SKIP_RETURN_CODE) with the reason printed: network namespaces need root.
#   distributed_faults.sh BUILD_DIR SOURCE_DIR CASE
# CASE: never_joins | link_lost | follower_killed | netshim_killed | network_outage | no_shim | hash_mismatch
source "$(dirname "$(readlink -f "$0")")/distributed_common.sh"

# kill_and_restart WHO ARGS...: netshim, follower and leader (ARGS for each) in one private
# namespace; WHO (follower | netshim) is killed -9 at 4 s and a new one started 1.5 s later. The
# first WHO logs into $OUT/f1 or $OUT/n1, the new one into f2 or n2 (stdout WHO.log, WHO2.log);
# $OUT/kill_restart gets the wall times of the kill and the restart, $OUT/exit_codes the exit
# codes of the leader, the follower and the netshim (the restarted one's for WHO).
kill_and_restart() {
  local who=$1
  shift
  in_netns bash -c '
    B=$1; S=$2; D=$3; W=$4; shift 4
    ND=$D; FD=$D
    case $W in netshim) ND=$D/n1 ;; follower) FD=$D/f1 ;; esac
    "$B/netshim/phaselead-netshim" "$S" "$@" --log-dir "$ND" > "$D/netshim.log" 2>&1 & SH=$!
    "$B/follower/phaselead-follower" "$S" "$@" --log-dir "$FD" > "$D/follower.log" 2>&1 & FO=$!
    "$B/leader/phaselead-leader" "$S" "$@" --log-dir "$D" > "$D/leader.log" 2>&1 & LE=$!
    if [ "$W" = netshim ]; then V=$SH; else V=$FO; fi
    sleep 4.0; kill -9 $V; t0=$(date +%s.%N); wait $V 2>/dev/null
    sleep 1.5
    "$B/$W/phaselead-$W" "$S" "$@" --log-dir "$D/${W:0:1}2" > "$D/${W}2.log" 2>&1 & R=$!
    echo "$t0 $(date +%s.%N)" > "$D/kill_restart"
    if [ "$W" = netshim ]; then SH=$R; else FO=$R; fi
    wait $LE; RL=$?; wait $FO; RF=$?; wait $SH; RS=$?
    echo "$RL $RF $RS" > "$D/exit_codes"
    echo "exit codes: leader $RL follower $RF netshim $RS (the $W restarted)"' _ "$B" "$SCEN" "$OUT" "$who" "$@"
}

case "$CASE" in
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
follower_killed)
  # Kill -9 the follower at ~4 s: the leader must reach its zero-force safe state within
  # expected delay + stale timeout + ramp of the last follower sample, say so, finish its run
  # and exit 0. A new follower then re-joins the session (resynchronisation) and the leader
  # leaves the safe state.
  kill_and_restart follower --duration 9 --seed 3
  read -r RL RF RS < "$OUT/exit_codes" && [ "$RL" = 0 ] && [ "$RF" = 0 ] || fail "leader or restarted follower failed"
  restart_checks  # the safe state in time, held, and fresh data within 1 s of the restart
  /usr/bin/python3 - "$OUT" <<'PY' || fail "the restarted follower did not re-join"
import json, sys
f2 = json.load(open(f"{sys.argv[1]}/f2/follower_stats.json"))
print(f"restarted follower joined the running session at tick {f2['first_tick']}")
assert f2["first_tick"] > 0
PY
  ;;
netshim_killed)
  # Kill -9 the netshim at ~4 s and start a new one 1.5 s later: the leader ramps to zero within
  # its stale limit and holds it, and authenticated data flows again within 1 s of the restart
  # with no manual step (the new shim re-joins the session and re-estimates its clock).
  kill_and_restart netshim --duration 9 --seed 3
  read -r RL RF RS < "$OUT/exit_codes" && [ "$RL" = 0 ] && [ "$RF" = 0 ] && [ "$RS" = 0 ] \
    || fail "a process failed around the netshim restart"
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
*) echo "unknown case $CASE"; exit 2 ;;
esac
echo "PASS: $CASE"
