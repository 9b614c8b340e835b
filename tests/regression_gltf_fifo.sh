#!/usr/bin/env bash
# A .gltf whose buffer URI names a FIFO must fail as invalid input (exit 3, one line naming the
# file), not block forever waiting for a writer. Today tinygltf opens the FIFO and blocks: this
# test is registered DISABLED (tests/regressions.cmake) until the glTF loader checks that
# every buffer URI is a regular file before reading it.
set -euo pipefail
source "$MB_SOURCE_DIR/tests/lib.sh"
mb_scratch regression_gltf_fifo

python3 - "$MB_SOURCE_DIR/fuzz/seeds/gltf/embedded.gltf" "$T/fifo.gltf" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["buffers"][0]["uri"] = "fifo.bin"
open(sys.argv[2], "w").write(json.dumps(m))
PY
mkfifo "$T/fifo.bin"
code=0
timeout 20 "$MASKBAKE" info "$T/fifo.gltf" </dev/null >"$T/out" 2>"$T/err" || code=$?
[ "$code" -ne 124 ] || fail "maskbake info blocked on a FIFO named as a glTF buffer"
[ "$code" -eq 3 ] || { cat "$T/err" >&2; fail "exit $code, expected 3"; }
[ "$(wc -l <"$T/err")" -eq 1 ] || fail "the error is not one line"
grep -q "fifo" "$T/err" || fail "the error does not name the file"
echo "regression_gltf_fifo: ok"
