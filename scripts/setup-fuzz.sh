#!/usr/bin/env bash
# Installs what scripts/fuzz.sh needs on top of scripts/setup.sh: Debian's clang, its
# compiler-rt (libFuzzer, ASan, UBSan runtimes), clang's OpenMP runtime and llvm-symbolizer
# (readable sanitizer stack traces). Only the fuzz script uses it. Idempotent: quick when all
# is there.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

packages=(clang libclang-rt-dev libomp-dev llvm)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup-fuzz: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# The runtime must be the one of the clang that compiles: link a trivial target to be sure.
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
printf '#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n' >"$probe/t.c"
if ! clang -fsanitize=fuzzer,address,undefined "$probe/t.c" -o "$probe/t" 2>"$probe/err"; then
  cat "$probe/err" >&2
  echo "setup-fuzz: clang $(clang -dumpversion) cannot link a libFuzzer target" >&2
  exit 1
fi
echo "setup-fuzz: clang $(clang -dumpversion) with libFuzzer present"
