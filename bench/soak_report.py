#!/usr/bin/python3
"""The soak run's report (bench/soak.sh writes the logs; this reads them, so it can be rerun).

  /usr/bin/python3 bench/soak_report.py OUT_DIR FOLLOWER_CLOCK_S

Per minute: RSS of each process (sampled from /proc by soak.sh), the 1 kHz threads' wake-up
p99.9 and late wake-ups (more than one period), stale ticks, the follower's clock-offset
estimate against the truth (the follower runs in a time namespace FOLLOWER_CLOCK_S ahead of the
leader, so the true session - local offset is -FOLLOWER_CLOCK_S), and the leader's filtered
delay measurement against the delay of the message it used. Then the run's totals from the
*_stats.json files and the goals. Writes OUT_DIR/soak_minutes.csv, soak_summary.json and
soak.png; exits 2 when the logs are unusable (a missed goal is reported, not an error).
"""
import csv
import json
import math
import os
import sys

GOALS = {"rss_growth_kib": 1024, "p999_ratio": 1.2, "clock_error_us": 200}


def quantile(v, q):
    if not v:
        return float("nan")
    s = sorted(v)
    return s[min(len(s) - 1, int(q * len(s)))]


def per_minute(path, fields):
    """{minute: {field: [values]}} from a station's per-tick log (minute 1 = ticks 0..59 999)."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            m = out.setdefault(int(r["tick"]) // 60000 + 1, {k: [] for k in fields})
            for k, fn in fields.items():
                x = fn(r)
                if x is not None and math.isfinite(x):
                    m[k].append(x)
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    d, follower_clock_s = sys.argv[1], float(sys.argv[2])
    try:
        rss = {int(r[0]): [int(x) for x in r[1:]] for r in (l.split() for l in open(f"{d}/rss.txt"))}
        stats = {w: json.load(open(f"{d}/{w}_stats.json")) for w in ("leader", "follower", "netshim")}
        # The machine's 1-minute load average at each sample (soak.sh), when it was recorded.
        load = {int(r[0]): float(r[1]) for r in (l.split() for l in open(f"{d}/load.txt"))} if os.path.exists(f"{d}/load.txt") else {}
    except (OSError, ValueError) as e:
        print(f"soak report: unusable logs in {d}: {e}", file=sys.stderr)
        sys.exit(2)
    us = lambda k: lambda r: float(r[k]) / 1e3
    leader = per_minute(f"{d}/leader.csv", {
        "wake": us("wake_latency_ns"), "stale": lambda r: float(r["stale_leader"] == "1"),
        "delay_err": lambda r: abs(float(r["delay_f2l_meas_filtered"]) - float(r["delay_f2l"])) * 1e3})
    truth = -follower_clock_s
    follower = per_minute(f"{d}/follower.csv", {
        "wake": us("wake_latency_ns"), "stale": lambda r: float(r["stale_follower"] == "1"),
        "clock_err": lambda r: abs(float(r["clock_offset"]) - truth) * 1e6})
    rows = []
    for m in sorted(rss):
        L, F = leader.get(m), follower.get(m)
        if not L or not F:
            continue
        rows.append({
            "minute": m, "rss_leader_kib": rss[m][0], "rss_follower_kib": rss[m][1], "rss_netshim_kib": rss[m][2],
            "wake_p999_leader_us": quantile(L["wake"], 0.999), "wake_p999_follower_us": quantile(F["wake"], 0.999),
            "late_leader": sum(x > 1000 for x in L["wake"]), "late_follower": sum(x > 1000 for x in F["wake"]),
            "stale_leader": int(sum(L["stale"])), "stale_follower": int(sum(F["stale"])),
            "clock_err_max_us": max(F["clock_err"], default=float("nan")),
            "delay_err_p99_ms": quantile(L["delay_err"], 0.99), "load1": load.get(m, float("nan"))})
    if len(rows) < 2:
        print("soak report: fewer than two complete minutes logged", file=sys.stderr)
        sys.exit(2)
    with open(f"{d}/soak_minutes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    summary = summarise(rows, stats, d)
    with open(f"{d}/soak_summary.json", "w") as f:
        json.dump({"minutes": rows, "summary": summary, "goals": GOALS}, f, indent=1)
    print_table(rows, summary)
    plot(d, rows)
    return 0


def summarise(rows, stats, d):
    k = min(5, len(rows) // 2)
    first, last = rows[:k], rows[-k:]
    s = {"minutes": len(rows), "window_minutes": k}
    for p in ("leader", "follower", "netshim"):
        s[f"rss_growth_{p}_kib"] = rows[-1][f"rss_{p}_kib"] - rows[0][f"rss_{p}_kib"]
    for p in ("leader", "follower"):
        a = max(r[f"wake_p999_{p}_us"] for r in first)
        b = max(r[f"wake_p999_{p}_us"] for r in last)
        s[f"wake_p999_first_{p}_us"], s[f"wake_p999_last_{p}_us"], s[f"p999_ratio_{p}"] = a, b, b / a
        s[f"deadline_misses_{p}"] = stats[p]["loop"]["deadline_misses"]
    s["safety_aborts"] = sum(bool(stats[p].get("aborted")) for p in ("leader", "follower"))
    s["exit_codes"] = dict(zip(("leader", "follower", "netshim"), (int(x) for x in open(f"{d}/exit_codes").read().split()))) \
        if os.path.exists(f"{d}/exit_codes") else None
    s["outside_window_netshim"] = sum(x["outside_window"] for x in stats["netshim"]["channels"].values())
    loads = [r["load1"] for r in rows if math.isfinite(r["load1"])]
    s["load1_min"], s["load1_max"] = (min(loads), max(loads)) if loads else (None, None)
    s["clock_err_max_us"] = max(r["clock_err_max_us"] for r in rows)
    s["delay_err_p99_max_ms"] = max(r["delay_err_p99_ms"] for r in rows)
    N = stats["netshim"]
    for who, ch, dirn in (("leader", "PHASELEAD_FOLLOWER_FORCE_DELAYED", "follower_to_leader"),
                          ("follower", "PHASELEAD_LEADER_STATE_DELAYED", "leader_to_follower")):
        c = stats[who]["channels"][ch]
        s[f"lost_{who}"] = c["missing"] - N[dirn]["lost_by_model"]
        s[f"replayed_{who}"] = sum(x["replayed"] for x in stats[who]["channels"].values())
    s["replayed_netshim"] = sum(x["replayed"] for x in N["channels"].values())
    s["goals"] = {
        "rss_growth": all(s[f"rss_growth_{p}_kib"] <= GOALS["rss_growth_kib"] for p in ("leader", "follower", "netshim")),
        "p999_ratio": all(s[f"p999_ratio_{p}"] <= GOALS["p999_ratio"] for p in ("leader", "follower")),
        "no_safety_abort": s["safety_aborts"] == 0,
        "clock_error": s["clock_err_max_us"] <= GOALS["clock_error_us"]}
    s["all_goals_met"] = all(s["goals"].values())
    return s


def print_table(rows, s):
    print(f"{'min':>3} | RSS [KiB] {'leader':>8} {'follower':>8} {'netshim':>8} | wake p99.9 [us] {'leader':>6} {'follower':>8} "
          f"| late {'L':>3} {'F':>3} | stale {'L':>3} {'F':>3} | clock err max [us] | delay err p99 [ms] | load")
    for r in rows:
        print(f"{r['minute']:>3} | {'':9} {r['rss_leader_kib']:>8} {r['rss_follower_kib']:>8} {r['rss_netshim_kib']:>8} | "
              f"{'':15} {r['wake_p999_leader_us']:>6.0f} {r['wake_p999_follower_us']:>8.0f} | {'':4} {r['late_leader']:>3} "
              f"{r['late_follower']:>3} | {'':5} {r['stale_leader']:>3} {r['stale_follower']:>3} | {r['clock_err_max_us']:>18.1f} | "
              f"{r['delay_err_p99_ms']:>18.2f} | {r['load1']:>4.1f}")
    ok = lambda b: "met" if b else "MISSED"
    g = s["goals"]
    print(f"RSS growth first->last minute: leader {s['rss_growth_leader_kib']} KiB, follower {s['rss_growth_follower_kib']} KiB, "
          f"netshim {s['rss_growth_netshim_kib']} KiB (goal <= {GOALS['rss_growth_kib']} KiB: {ok(g['rss_growth'])})")
    print(f"wake-up p99.9, last {s['window_minutes']} min / first {s['window_minutes']} min: leader "
          f"{s['wake_p999_last_leader_us']:.0f}/{s['wake_p999_first_leader_us']:.0f} us = {s['p999_ratio_leader']:.2f}, follower "
          f"{s['wake_p999_last_follower_us']:.0f}/{s['wake_p999_first_follower_us']:.0f} us = {s['p999_ratio_follower']:.2f} "
          f"(goal <= {GOALS['p999_ratio']}: {ok(g['p999_ratio'])})")
    print(f"safety aborts {s['safety_aborts']} ({ok(g['no_safety_abort'])}); clock-offset error max {s['clock_err_max_us']:.1f} us "
          f"(goal <= {GOALS['clock_error_us']} us: {ok(g['clock_error'])}); delay-estimate error p99 max {s['delay_err_p99_max_ms']:.2f} ms")
    print(f"exit codes {s['exit_codes']}; netshim time-window rejections {s['outside_window_netshim']}")
    print(f"deadline misses leader {s['deadline_misses_leader']}, follower {s['deadline_misses_follower']}; real messages lost "
          f"(model drops excluded) leader {s['lost_leader']}, follower {s['lost_follower']}; replay-window rejections leader "
          f"{s['replayed_leader']}, follower {s['replayed_follower']}, netshim {s['replayed_netshim']}")


def plot(d, rows):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("soak report: matplotlib missing (apt-get install python3-matplotlib): no plot")
        return
    m = [r["minute"] for r in rows]
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for p in ("leader", "follower", "netshim"):
        ax[0].plot(m, [r[f"rss_{p}_kib"] / 1024 for r in rows], label=p)
    ax[0].set_ylabel("RSS [MiB]")
    for p in ("leader", "follower"):
        ax[1].plot(m, [r[f"wake_p999_{p}_us"] for r in rows], label=p)
    ax[1].set_ylabel("wake-up p99.9 [µs]")
    ax[2].plot(m, [r["clock_err_max_us"] for r in rows], color="C1")
    ax[2].axhline(GOALS["clock_error_us"], ls="--", color="k", lw=0.8)
    ax[2].set_ylabel("clock offset err [µs]")
    ax[3].plot(m, [r["delay_err_p99_ms"] for r in rows], color="C2")
    ax[3].set_ylabel("delay est. err p99 [ms]")
    ax[3].set_xlabel("minute")
    for a in ax[:2]:
        a.legend(fontsize=8)
    fig.suptitle("phaselead soak: leader, follower (+1 h clock), netshim in a private namespace")
    fig.tight_layout()
    fig.savefig(f"{d}/soak.png", dpi=100)


if __name__ == "__main__":
    sys.exit(main())
