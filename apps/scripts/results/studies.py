"""Studies that have their own scripts or long runs: the delay-estimate study, the offline tuner
(optional: minutes) and the distributed run (optional: root, about a minute of 1 kHz processes)."""
import csv
import os

from . import section
from .runner import ROOT, Sweep, table, mean, pct, paper, paper_pair

STUDY = [("unilateral_position", "nrmse"), ("fig19_triangular_one_port", None), ("fig19_triangular_two_port", None)]


@section("delay_estimate", "Delay-estimate errors (the paper's open question)")
def delay_estimate(ctx):
    out = ctx.path("delay_estimate")
    ctx.run(["bash", "apps/scripts/run_delay_estimate_study.sh", ctx.build, out, str(ctx.seeds)])
    sw = {(s, k): Sweep(ctx.read_json(f"{out}/{s}_{k}.json")) for s, _ in STUDY for k in ("bias", "noise")}
    uni, one, two = "unilateral_position", "fig19_triangular_one_port", "fig19_triangular_two_port"
    fe = lambda s, k, x: mean(sw[(s, k)][x], "paired_force_error_pct")  # noqa: E731
    act = lambda s, k, x: mean(sw[(s, k)][x], "paired_activation_pct")  # noqa: E731
    nr = lambda k, x: mean(sw[(uni, k)][x], "nrmse")  # noqa: E731
    rows = []
    points = [("bias", x) for x in sorted(sw[(uni, "bias")].keys())] + \
             [("noise", x) for x in sorted(sw[(uni, "noise")].keys()) if x]
    for k, x in points:
        label = ("none" if x == 0 else f"bias {x:+.0f} ms") if k == "bias" else f"noise σ {x:.0f} ms"
        rows.append([label, f"{nr(k, x):.3f}", f"{pct(fe(one, k, x))} / {pct(act(one, k, x))}",
                     f"{pct(fe(two, k, x))} / {pct(act(two, k, x))}"])
    body = [table(["clock-offset error", "unilateral NRMSE (one-port)", "one-port: force error / activation (paired)",
                   "two-port: force error / activation (paired)"], rows)]
    bias = sorted(sw[(uni, "bias")].keys())
    noise = sorted(x for x in sw[(uni, "noise")].keys() if x)
    best = min(bias, key=lambda x: nr("bias", x))
    small = [x for x in bias if abs(x) <= 20]
    body.append(
        f"{ctx.seeds} seeds. The follower's clock reads wrong by e (`[clock] offset_error_ms` bias, `offset_noise_ms` a "
        "wandering Gauss–Markov error), so every delay the leader measures is off by e; unilateral: one-port, constant "
        "100 ms, ξ = 1.2 (with a constant error and ξ = 1 the two-port output is the one-port's); bilateral: the Fig. 19 "
        "condition, ξ = 1.2 one-port, 1.0 two-port. The paper assumes a known delay and reports no figure for this. "
        f"The one-port leads by ξ·(D + e), so a bias acts like a wrong ξ: the unilateral NRMSE is lowest at a bias of "
        f"{best:+.0f} ms ({nr('bias', best):.3f}, unbiased {nr('bias', 0.0):.3f}) and grows to {nr('bias', bias[-1]):.3f} "
        f"at {bias[-1]:+.0f} ms. A wandering error hurts more than a bias of its size: σ = {noise[0]:.0f} ms gives "
        f"{nr('noise', noise[0]):.3f}, σ = {noise[-1]:.0f} ms {nr('noise', noise[-1]):.3f}. In the bilateral condition "
        f"the one-port's force error goes from {pct(fe(one, 'bias', 0.0))} unbiased to {pct(fe(one, 'bias', bias[-1]))} at "
        f"{bias[-1]:+.0f} ms and {pct(fe(one, 'noise', noise[-1]))} at σ = {noise[-1]:.0f} ms; the two-port, which "
        "decomposes the undelayed force at the source (the error enters only its regeneration time), stays between "
        f"{pct(min(fe(two, 'bias', x) for x in small))} and {pct(max(fe(two, 'bias', x) for x in small))} for "
        f"|e| ≤ 20 ms and between {pct(min(fe(two, 'noise', x) for x in noise))} and "
        f"{pct(max(fe(two, 'noise', x) for x in noise))} under noise.")
    return "\n\n".join(body), []


def _csv_rows(path):
    with open(os.path.join(ROOT, path)) as f:
        return list(csv.DictReader(f))


@section("tune", "Offline tuning (`phaselead-tune`, Figs. 6, 10)", optional="tune")
def tune(ctx):
    out = ctx.path("tune")
    ctx.run([ctx.tool("phaselead-tune"), "--out", out, "--fresh"])
    anc = _csv_rows(f"{out}/anc.csv")
    best = min(anc, key=lambda r: float(r["anc_mean"]))
    at3 = next((r for r in anc if abs(float(r["f_max"]) - 3.0) < 1e-9), None)
    xi = _csv_rows(f"{out}/xi.csv")
    bx = min(xi, key=lambda r: float(r["nrmse_tuned_mean"]))
    x12 = next((r for r in xi if abs(float(r["xi"]) - 1.2) < 1e-9), None)
    study = [r for r in _csv_rows(f"{out}/study.csv") if abs(float(r["delay_ms"]) - 100) < 1e-9]
    rows = [["best f_max (Fig. 6, ANC eq. 15)", "3 Hz", f"{float(best['f_max']):.1f} Hz (ANC {float(best['anc_mean']):.3f}"
             + (f"; 3 Hz: {float(at3['anc_mean']):.3f})" if at3 else ")")],
            ["best ξ at 100 ms (Fig. 10, held-out signals)", "1.2", f"{float(bx['xi']):.1f} (NRMSE "
             f"{float(bx['nrmse_tuned_mean']):.3f}" + (f"; ξ = 1.2: {float(x12['nrmse_tuned_mean']):.3f})" if x12 else ")")]]
    rows += [[f"held-out NRMSE at 100 ms, `{r['predictor']}`", "—", f"{float(r['nrmse_mean']):.3f} ± {float(r['nrmse_std']):.3f}"]
             for r in study]
    body = table(["", "paper", "ours"], rows) + (
        f"\n\nEvery table, the PNGs (`/usr/bin/python3 apps/scripts/plot_tune.py {out}`) and a loadable `tuned.toml` are in "
        f"`{out}/`; `summary.md` there puts them beside the paper's figures.")
    return body, [["Fig. 6: best f_max (ANC)", "3 Hz", f"{float(best['f_max']):.1f} Hz"],
                  ["Fig. 10 (tuner, held-out signals): best ξ at 100 ms", "1.2", f"{float(bx['xi']):.1f}"]]


@section("distributed", "Distributed run against the simulator (three processes over LCM at 1 kHz)", optional="distributed")
def distributed(ctx):
    out, secs, load = ctx.path("distributed"), "30", os.getloadavg()[0]
    ctx.run(["bash", "apps/scripts/run_distributed_demo.sh", ctx.build, out, secs])
    j = ctx.read_json(f"{out}/report.json")
    d, s, dev = j["distributed"], j["simulator"], j.get("deviation", {})
    p = paper("fig19_triangular_one_port")
    keys = [("force error index, before", "force_error_before", "force_error_before_pct"),
            ("force error index, after", "force_error_after", "force_error_after_pct"),
            ("activation index, before", "activation_before", "activation_before_pct"),
            ("activation index, after", "activation_after", "activation_after_pct")]
    rows = [[lab, "—", f"{s[k]:.3f}", f"{d[k]:.3f}", f"{dev.get(dk, float('nan')):.2f} %"] for lab, k, dk in keys]
    rows.append(["force error change, before→after", f"{p['force_error_pct']:+.1f} %", pct(s["force_error_change_pct"]),
                 pct(d["force_error_change_pct"]), f"{dev.get('force_error_change_pp', float('nan')):.2f} pp"])
    rows.append(["activation change, before→after", f"{p['activation_pct']:+.1f} %", pct(s["activation_change_pct"]),
                 pct(d["activation_change_pct"]), f"{dev.get('activation_change_pp', float('nan')):.2f} pp"])
    if "paired" in d and "paired" in s:
        for lab, k in (("force error change, paired", "force_error_change_pct"), ("activation change, paired", "activation_change_pct")):
            rows.append([lab, "", pct(s["paired"][k]), pct(d["paired"][k]), ""])
    a = j.get("agreement", {})
    body = table(["metric", "paper (hardware)", "simulator, same seed", "distributed", "difference"], rows)
    body += (f"\n\n{secs} s per run, compensator on half way, in a private network namespace (root), load average "
             f"{load:.1f} at the start. {a.get('bit_identical_ticks', 0)} of {a.get('common_ticks', 0)} common ticks "
             f"bit-identical to the simulator; {a.get('off_schedule_ticks', 0)} ticks used another message than the "
             "simulator's (late releases or ticks on a loaded machine; each such tick is amplified by the delayed loop).")
    body += "\n\n" + _loop_table(out)
    worst = max(dev.get(k, 0.0) for _, _, k in keys)
    return body, [["distributed vs simulator, same seed: largest index difference", "—", f"{worst:.2f} %"]]


def _loop_table(out):
    """Each station's 1 kHz loop in cyclictest's terms, from its *_stats.json."""
    rows = []
    for name in ("leader", "follower"):
        j = ctx_json(f"{out}/{name}_stats.json")
        lp, lat = j["loop"], j["loop"]["latency_us"]
        rows.append([name, lp["cycles"], f"{lat['avg']:.1f}", f"{lat['p99']:.1f}", f"{lat['p99_9']:.1f}", f"{lat['max']:.1f}",
                     lp["deadline_misses"], "yes" if j["realtime"]["fully_realtime"] else "no"])
    return table(["process", "cycles", "wake-up latency avg [µs]", "p99", "p99.9", "max", "deadline misses",
                  "fully real-time"], rows)


def ctx_json(rel):
    import json
    with open(os.path.join(ROOT, rel)) as f:
        return json.load(f)


@section("soak", "Soak: the three processes for an hour", optional="soak")
def soak(ctx):
    """Reads the logs of a soak run in out/results/soak (bench/soak.sh 60 build out/results/soak, about
    61 minutes, as root) and makes its table again with bench/soak_report.py; runs the soak first
    when there are no logs."""
    out = ctx.path("soak")
    if not os.path.exists(os.path.join(ROOT, out, "leader_stats.json")):
        ctx.run(["bash", "bench/soak.sh", "60", ctx.build, out])
    else:
        ctx.commands.append((f"bash bench/soak.sh 60 {ctx.build} {out}   # the run itself, read from its logs", 0.0))
    ctx.run(["/usr/bin/python3", "bench/soak_report.py", out, "3600"])
    j = ctx.read_json(f"{out}/soak_summary.json")
    s, g, mins = j["summary"], j["goals"], j["minutes"]
    every = max(1, len(mins) // 12)
    rows = [[r["minute"], r["rss_leader_kib"], r["rss_follower_kib"], r["rss_netshim_kib"], f"{r['wake_p999_leader_us']:.0f}",
             f"{r['wake_p999_follower_us']:.0f}", r["late_leader"], r["late_follower"], f"{r['clock_err_max_us']:.1f}",
             f"{r['delay_err_p99_ms']:.2f}", f"{r.get('load1', float('nan')):.1f}"]
            for i, r in enumerate(mins) if i % every == 0 or i == len(mins) - 1]
    body = table(["minute", "RSS leader [KiB]", "follower", "netshim", "wake-up p99.9 leader [µs]", "follower",
                  "late wake-ups leader", "follower", "clock-offset error max [µs]", "delay-estimate error p99 [ms]",
                  "load average"], rows)
    met = lambda k: "met" if s["goals"][k] else "**missed**"
    w = s["window_minutes"]
    goals = [
        ["RSS growth, first to last minute", f"≤ {g['rss_growth_kib']} KiB",
         f"leader {s['rss_growth_leader_kib']}, follower {s['rss_growth_follower_kib']}, netshim {s['rss_growth_netshim_kib']} KiB",
         met("rss_growth")],
        [f"wake-up p99.9, last {w} min / first {w} min", f"≤ {g['p999_ratio']}",
         f"leader {s['p999_ratio_leader']:.2f}, follower {s['p999_ratio_follower']:.2f}", met("p999_ratio")],
        ["safety aborts", "0", str(s["safety_aborts"]), met("no_safety_abort")],
        ["clock-offset error (follower, 1 h ahead), max", f"≤ {g['clock_error_us']} µs", f"{s['clock_err_max_us']:.1f} µs",
         met("clock_error")]]
    body += "\n\n" + table(["goal", "bound", "measured", ""], goals)
    ec = s.get("exit_codes") or {}
    body += (f"\n\nExit codes of the run: leader {ec.get('leader', '?')}, follower {ec.get('follower', '?')}, netshim "
             f"{ec.get('netshim', '?')} (0 = finished; README, \"Exit codes\"); the netshim dropped "
             f"{s.get('outside_window_netshim', '?')} messages as outside its time window.")
    rel = lambda line: line.strip().replace(ROOT + os.sep, "")  # paths relative to the repository
    why = [f"`{rel(line)}`" for who in ("leader", "follower", "netshim") if os.path.exists(os.path.join(ROOT, out, f"{who}.log"))
           for line in open(os.path.join(ROOT, out, f"{who}.log")) if "FAILED" in line or "SECURITY ALARM:" in line]
    if why:
        body += " What the processes said at the end: " + "; ".join(why) + "."
    body += (f"\n\n{s['minutes']} minutes; every {every}th minute shown, all of them in `{out}/soak_minutes.csv` and "
             f"`{out}/soak.png`. Deadline misses: leader {s['deadline_misses_leader']}, follower {s['deadline_misses_follower']}. "
             f"Real messages lost (the delay model's drops excluded): leader {s['lost_leader']}, follower {s['lost_follower']}. "
             f"Replay-window rejections: leader {s['replayed_leader']}, follower {s['replayed_follower']}, netshim "
             f"{s['replayed_netshim']}. The delay-estimate error is the leader's filtered measured delay against the delay of "
             "the message it used, per tick. " + (f"The machine's load average ranged {s['load1_min']:.1f}-{s['load1_max']:.1f} "
             f"over the run ({os.cpu_count()} cores; other work ran beside it)." if s.get("load1_min") is not None else ""))
    return body, [["soak, 60 min: RSS growth / clock-offset error max", "—",
                   f"{max(s['rss_growth_leader_kib'], s['rss_growth_follower_kib'], s['rss_growth_netshim_kib'])} KiB / "
                   f"{s['clock_err_max_us']:.0f} µs"]]
