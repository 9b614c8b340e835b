#!/usr/bin/env bash
# Installs every Debian package maskbake needs to build, test and benchmark, and the npm
# packages of its build and test tools (the Khronos glTF validator; web/: three.js, esbuild,
# playwright-core). The Python module's test uses Debian's python3 with numpy, setuptools, wheel
# and venv. Idempotent: quick when all is there.
# --fuzz (used by scripts/fuzz.sh) adds Debian's clang, its compiler-rt (libFuzzer, ASan and
# UBSan runtimes), clang's OpenMP runtime and llvm-symbolizer, and checks that clang links a
# libFuzzer target.
set -euo pipefail
cd "$(dirname "$0")/.."
fuzz=0
[ "${1:-}" = "--fuzz" ] && fuzz=1

packages=(
  build-essential cmake pkg-config git python3
  libembree-dev libopenmesh-dev libopenimageio-dev openimageio-tools
  libtinygltf-dev nlohmann-json3-dev libmeshoptimizer-dev libjansson-dev libcmocka-dev libxxhash-dev
  gnuplot-nox fonts-dejavu-core parallel chromium strace
  python3-numpy python3-setuptools python3-wheel python3-venv
)
[ $fuzz -eq 1 ] && packages+=(clang libclang-rt-dev libomp-dev llvm)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm run the glTF validator, bundle report.html's 3D view (esbuild, three.js) and
# drive chromium in its browser test (playwright-core); any working node >= 18 will do.
need_node=0
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || need_node=1

if [ ${#missing[@]} -gt 0 ] || [ $need_node -eq 1 ]; then
  [ $need_node -eq 1 ] && missing+=(nodejs npm)
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ -f scripts/node/package.json ]; then
  if [ ! -d scripts/node/node_modules/gltf-validator ]; then
    echo "setup: installing the glTF validator (npm)"
    npm ci --prefix scripts/node --no-audit --no-fund --loglevel=error >/dev/null
  fi
fi
# web/: three.js and esbuild for the build (report.html's bundled 3D view), playwright-core for
# its browser test (Debian's chromium; playwright downloads no browser).
if [ ! -f web/node_modules/.package-lock.json ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
  echo "setup: installing web/ (npm: three, esbuild, playwright-core)"
  npm ci --prefix web --no-audit --no-fund --loglevel=error >/dev/null
fi
if [ $fuzz -eq 1 ]; then
  # The runtime must be the one of the clang that compiles: link a trivial target to be sure.
  probe=$(mktemp -d)
  trap 'rm -rf "$probe"' EXIT
  printf '#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n' >"$probe/t.c"
  if ! clang -fsanitize=fuzzer,address,undefined "$probe/t.c" -o "$probe/t" 2>"$probe/err"; then
    cat "$probe/err" >&2
    echo "setup: clang $(clang -dumpversion) cannot link a libFuzzer target" >&2
    exit 1
  fi
  echo "setup: clang $(clang -dumpversion) with libFuzzer present"
fi
echo "setup: all dependencies present"
