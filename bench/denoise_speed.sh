#!/usr/bin/env bash
# What the denoiser costs, in one sitting: the demo (fixtures/demo) at SIZE^2, AO only, 2 threads,
# baked as raw 64 rays, raw 16 rays and 16 rays + --denoise on, ROUNDS times in rotating order so
# that load drifts hit every case alike. Per case the medians of report.json's seconds (bake,
# denoise) and of the process's CPU seconds (user + sys); then the figure that matters, the wall
# time of 16 rays + filter (bake + denoise) over raw 64's, as a median of each round's ratio, and
# the filter's CPU seconds (16 + filter's process minus raw 16's). With BASELINE=path/to/maskbake
# (an older build) its 16 + filter joins each round too, and the filter's seconds are compared.
#
# usage: bash bench/denoise_speed.sh [--rounds N] [--size N]   (default 5 rounds, 1024)
# Needs the maskbake build in build/ (scripts/build.sh), or MASKBAKE=path/to/maskbake.
# Exit 0, 1 a run failed, 2 usage.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
M=${MASKBAKE:-$PWD/build/maskbake}
[ -x "$M" ] || { echo "build maskbake first (scripts/build.sh)" >&2; exit 1; }
[ -z "${BASELINE:-}" ] || [ -x "$BASELINE" ] || { echo "BASELINE=$BASELINE is not executable" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
python3 - "$M" "${BASELINE:-}" "$out" "$@" <<'PY'
import argparse, json, os, resource, statistics, subprocess, sys
m, baseline, out = sys.argv[1:4]
ap = argparse.ArgumentParser(prog="bash bench/denoise_speed.sh")
ap.add_argument("--rounds", type=int, default=5)
ap.add_argument("--size", default="1024")
a = ap.parse_args(sys.argv[4:])
rounds, size = a.rounds, a.size
cases = [("raw 64", m, ["--samples", "64"]), ("raw 16", m, ["--samples", "16"]),
         ("16 + filter", m, ["--samples", "16", "--denoise", "on"])]
if baseline:
    cases.append(("16 + filter, baseline", baseline, ["--samples", "16", "--denoise", "on"]))
runs = {name: [] for name, _, _ in cases}
for r in range(rounds):
    for k in range(len(cases)):
        name, exe, extra = cases[(k + r) % len(cases)]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        p = subprocess.run([exe, "bake", "--low", "fixtures/demo/low.obj", "--high", "fixtures/demo/high.ply",
                            "--size", size, "--outputs", "ao", "--threads", "2", "--quiet", "--force",
                            "--out", os.path.join(out, "o")] + extra, capture_output=True, text=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            sys.exit("denoise_speed: %s failed: %s" % (name, p.stderr.strip()))
        s = json.load(open(os.path.join(out, "o", "report.json")))["seconds"]
        cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        runs[name].append({"bake": s["bake"], "denoise": s["denoise"], "wall": s["bake"] + s["denoise"], "cpu": cpu})
med = lambda name, key: statistics.median(x[key] for x in runs[name])
print("demo at %s^2, AO, 2 threads, %d rounds; load average before/after: see below" % (size, rounds))
print("| case | bake s | denoise s | bake + denoise s | process CPU s |")
print("|---|---:|---:|---:|---:|")
for name, _, _ in cases:
    print("| %s | %.3f | %.3f | %.3f | %.2f |" % (name, med(name, "bake"), med(name, "denoise"), med(name, "wall"),
                                                 med(name, "cpu")))
ratios = sorted(a["wall"] / b["wall"] for a, b in zip(runs["16 + filter"], runs["raw 64"]))
print("16 + filter over raw 64, bake + denoise wall: median %.2fx (rounds %.2f-%.2f)" %
      (statistics.median(ratios), ratios[0], ratios[-1]))
print("the filter's CPU seconds (16 + filter minus raw 16, medians): %.2f" % (med("16 + filter", "cpu") - med("raw 16", "cpu")))
if baseline:
    f = sorted(a["denoise"] / b["denoise"] for a, b in zip(runs["16 + filter"], runs["16 + filter, baseline"]))
    print("the filter's seconds over the baseline's: median %.2fx (rounds %.2f-%.2f); its CPU seconds: %.2f" %
          (statistics.median(f), f[0], f[-1], med("16 + filter, baseline", "cpu") - med("raw 16", "cpu")))
PY
rc=$?
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
exit $rc
