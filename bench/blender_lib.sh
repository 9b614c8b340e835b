# blender_lib.sh - the set-up the Blender benchmark scripts share (sourced from the project root).

# bench_need_blender NAME WHAT: exits 77 (skipped, as ctest counts it) with a message naming what
# needs Blender when it is not installed: the scripts skip rather than fail or pass without it.
bench_need_blender() {
    command -v blender >/dev/null 2>&1 && return 0
    echo "$1: skipped: blender is not installed ($2; Debian: apt-get install blender python3-numpy)"
    exit 77
}

# bench_setup NAME OUT LOG BUILD: creates OUT, starts OUT/LOG afresh, builds maskbake when BUILD
# is 1 (scripts/build.sh, into $MB_BUILD_DIR or build/), and sets $log and $maskbake; exits 1
# with a message when a step fails.
bench_setup() {
    mkdir -p "$2" || exit 1
    log="$2/$3"
    : >"$log"
    local build_dir="${MB_BUILD_DIR:-build}"
    if [ "$4" = 1 ]; then
        MB_BUILD_DIR="$build_dir" bash scripts/build.sh >>"$log" 2>&1 || { echo "$1: build failed (see $log)" >&2; exit 1; }
    fi
    maskbake="$build_dir/maskbake"
    [ -x "$maskbake" ] || { echo "$1: $maskbake missing" >&2; exit 1; }
}
