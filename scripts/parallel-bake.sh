#!/usr/bin/env bash
# parallel-bake.sh - a sharded bake on GNU parallel: N shards spread over the given ssh logins,
# then one merge here. Every host needs maskbake and the inputs under the same paths (a shared
# filesystem): the shards run in this directory on each host (--workdir .).
#
#   scripts/parallel-bake.sh -n N -S SSHLOGINS --parts DIR --out DIR -- BAKE_ARGS...
#   e.g. -n 8 -S 2/host1,2/host2   (2 jobs at once on each host)   or   -S :   (this machine)
#
# MASKBAKE names the binary (default: maskbake on PATH). Exit: 0 ok, 2 usage, else the first
# failing shard's or the merge's code (parallel --halt now,fail=1 stops the rest).
set -euo pipefail
usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
n="" logins="" parts="" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    -n) n="${2:-}"; shift 2 ;;
    -S) logins="${2:-}"; shift 2 ;;
    --parts) parts="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --) shift; break ;;
    *) usage ;;
  esac
done
[[ "$n" =~ ^[1-9][0-9]*$ ]] && [ -n "$logins" ] && [ -n "$parts" ] && [ -n "$out" ] && [ $# -gt 0 ] || usage
mb="${MASKBAKE:-maskbake}"
# parallel runs the command through a shell on each host: quote every argument once.
quoted=$(printf '%q ' "$mb" bake "$@" --out "$parts" --quiet)
seq 1 "$n" | parallel --sshlogin "$logins" --workdir . --halt now,fail=1 "$quoted --shard {}/$n"
parts_list=()
for k in $(seq 1 "$n"); do parts_list+=("$parts/part-$k-of-$n.json"); done
"$mb" merge "${parts_list[@]}" --out "$out" --quiet
