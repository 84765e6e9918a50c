#!/usr/bin/python3
"""Writes RESULTS.md from the tools' own output: every table and every number in its prose comes
from a command run here (the sections live in apps/scripts/results/, one function each).

  /usr/bin/python3 apps/scripts/write_results.py [--build build] [--seeds 10]
        [--only KEY[,KEY...]] [--with tune,distributed,soak] [--list] [--output RESULTS.md]

--only regenerates those sections and keeps every other one as it is in the existing file;
--with adds the optional sections (tune: minutes of CPU; distributed: root, about a minute of
1 kHz processes in a private network namespace; soak: the table of the logs in out/results/soak,
after running bench/soak.sh there for 60 minutes, as root, if it has no logs yet). Build the tools first, e.g.
  cmake --build build --target phaselead-sim phaselead-compensate phaselead-signal \\
        phaselead-evaluate phaselead-tune-bilateral -j2
"""
import argparse
import datetime
import importlib
import os
import re
import resource
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import results  # noqa: E402
from results.runner import ROOT, Ctx, ToolFailed, commands_block, table  # noqa: E402

INTRO = """# phaselead — measured results

Every table below is written by `apps/scripts/write_results.py` from the tools' own output (JSON
summaries and printed tables), and every number in the prose is filled in by the same script:
nothing here is typed by hand except the paper's figures, which come from the scenario files'
`[paper]` tables or are quoted from the paper with their figure number. The paper's figures are
hardware measurements; ours are simulations (`phaselead-sim`, deterministic per seed) unless a
section says otherwise. Each section shows the commands that produced it, run from the
repository root after building (README.md, "Quick start"), and its footer the time they took.
The optional sections (`--with tune`, `--with distributed`) keep the output of their last run
until they are run again. The method and the metrics are explained in ARCHITECTURE.md."""


def block(key, text):
    return f"<!-- BEGIN {key} -->\n{text}\n<!-- END {key} -->"


def read_blocks(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        text = f.read()
    return {m.group(1): m.group(2) for m in re.finditer(r"<!-- BEGIN (\S+) -->\n(.*?)\n<!-- END \1 -->", text, re.S)}


def glance_rows(old_text):
    """Existing glance rows by section: {key: [row lines]} (each row ends with <!-- from:KEY -->)."""
    rows = {}
    for line in (old_text or "").splitlines():
        m = re.search(r"<!-- from:(\S+) -->$", line)
        if m:
            rows.setdefault(m.group(1), []).append(line)
    return rows


def run_section(sec, ctx):
    ctx.commands = []
    t0, r0 = time.monotonic(), resource.getrusage(resource.RUSAGE_CHILDREN)
    body, glance = sec.fn(ctx)
    wall, r1 = time.monotonic() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime
    stamp = datetime.date.today().isoformat()
    text = (f"## {sec.title}\n\n{commands_block(ctx.commands)}\n\n{body}\n\n"
            f"*Regenerate: `/usr/bin/python3 apps/scripts/write_results.py --only {sec.key}"
            f"{' --with ' + sec.optional if sec.optional else ''}` — {wall:.0f} s wall, {cpu:.0f} s CPU on {stamp}.*")
    lines = ["| " + " | ".join(r) + f" | <!-- from:{sec.key} -->" for r in glance]
    return text, lines, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--only", default="", help="comma list of section keys (see --list)")
    ap.add_argument("--with", dest="with_", default="", help="optional sections to run: tune, distributed, soak")
    ap.add_argument("--output", default=os.path.join(ROOT, "RESULTS.md"))
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    for m in results.MODULES:
        importlib.import_module(f"results.{m}")
    if a.list:
        for s in results.SECTIONS:
            print(f"{s.key:<18} {s.title}" + (f"  [optional: --with {s.optional}]" if s.optional else ""))
        return 0
    keys = {s.key for s in results.SECTIONS}
    only = [k for k in a.only.split(",") if k]
    with_ = {k for k in a.with_.split(",") if k}
    for k in only:
        if k not in keys:
            sys.exit(f"write_results.py: unknown section '{k}' (--list shows them)")
    todo = ([s for s in results.SECTIONS if s.key in only] if only else
            [s for s in results.SECTIONS if not s.optional or s.optional in with_])
    ctx = Ctx(a.build, a.seeds)
    load0, t0 = os.getloadavg()[0], time.monotonic()
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = {}
    for s in todo:
        print(f"== {s.key}: {s.title}", flush=True)
        try:
            done[s.key] = run_section(s, ctx)
        except ToolFailed as e:
            sys.exit(f"write_results.py: section {s.key}: {e}")
        print(f"   {done[s.key][2]:.1f} s", flush=True)
    total = time.monotonic() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = cpu1.ru_utime + cpu1.ru_stime - cpu0.ru_utime - cpu0.ru_stime
    old = read_blocks(a.output)  # read now, not at the start: another --only run may have finished meanwhile
    old_glance = glance_rows(old.get("glance"))
    parts, glance, contents = [], [], []
    for s in results.SECTIONS:
        key = f"section:{s.key}"
        if s.key in done:
            parts.append(block(key, done[s.key][0]))
            glance += done[s.key][1]
        elif key in old:
            parts.append(block(key, old[key]))
            glance += old_glance.get(s.key, [])
        else:
            how = f"--with {s.optional}` (it takes minutes)" if s.optional else f"--only {s.key}`"
            parts.append(block(key, f"## {s.title}\n\n*Not generated yet: run `/usr/bin/python3 "
                                    f"apps/scripts/write_results.py {how}.*"))
        contents.append(f"- [{s.title}](#{anchor(s.title)})")
    if only and "header" in old:
        header = old["header"]
    else:
        header = (f"{INTRO}\n\nThis file was last regenerated {'in part' if only else 'in full'} on {datetime.date.today().isoformat()} with "
                  f"`/usr/bin/python3 apps/scripts/write_results.py{' --with ' + ','.join(sorted(with_)) if with_ else ''}`"
                  f" ({a.seeds} seeds per point): {total:.0f} s wall and {cpu:.0f} s of CPU on {os.cpu_count()} cores, "
                  f"load average {load0:.1f} at the start (the wall time grows with other work on the machine).")
    gl = "## At a glance\n\n" + table(["what", "paper", "ours"], []) + "\n" + "\n".join(glance)
    text = "\n\n".join([block("header", header), block("glance", gl), "## Contents\n\n" + "\n".join(contents)] + parts)
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        f.write(text + "\n")
    os.replace(tmp, a.output)
    print(f"wrote {a.output} ({', '.join(done)}) in {total:.0f} s wall, {cpu:.0f} s CPU")
    return 0


def anchor(title):
    """GitHub's heading anchor."""
    t = re.sub(r"[^\w\- ]", "", title.lower(), flags=re.U)
    return t.replace(" ", "-")


if __name__ == "__main__":
    sys.exit(main())
