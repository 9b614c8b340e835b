#!/usr/bin/env bash
# update-golden.sh - regenerates fixtures/golden/: small golden bakes of the fixtures and the
# tolerances tests/cli_golden.sh compares against, derived from noise measured here.
#
#   bash scripts/update-golden.sh            (after a build; MB_BUILD_DIR=build by default)
#
# For each fixture it bakes the golden with seed 0 and keeps its images (mask.png, orm.png).
# Then it bakes the same fixture with NOISE_SEEDS other seeds and compares each with the golden
# (`maskbake compare --json`). A new seed is a new, independent draw of the AO noise, which is
# what a change in the sampler or in the ray offsets amounts to. Per fixture it takes, over all
# channels of both images, the largest RMSE and the largest |bias| (mean of golden minus mean of
# bake) of each seed, and sets
#   max_rmse = max(mean(rmse) + SIGMAS * sd(rmse), RMSE_FLOOR)
#   max_bias = max(|mean(bias)| + SIGMAS * sd(bias), BIAS_FLOOR)
# The floors (one 8-bit step of RMSE, half a step of bias) keep a noise-free fixture (the seam
# cube's AO is exactly 1) from demanding identical bits. Everything measured is written to
# fixtures/golden/golden.json next to the tolerances; tests/cli_golden.sh reads it.
# Regenerate only when a change is meant to alter the bakes (see fixtures/golden/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${MB_BUILD_DIR:-build}"
MASKBAKE="$build_dir/maskbake"
FIXTURES_BIN="$build_dir/maskbake-fixtures"
[ -x "$MASKBAKE" ] && [ -x "$FIXTURES_BIN" ] || { echo "update-golden: build first (scripts/build.sh)" >&2; exit 2; }

SIZE=128
SAMPLES=256
NOISE_SEEDS=(1 2 3 4 5 6 7 8)
SIGMAS=6
RMSE_FLOOR=0.0039216  # 1/255
BIAS_FLOOR=0.0019608  # 0.5/255
# name, then where its meshes come from: a committed folder under fixtures/, or
# "generate" (maskbake-fixtures NAME).
FIXTURES=("well fixtures/well" "demo fixtures/demo" "seam-cube generate")

golden=fixtures/golden
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$golden"

bake_args=(--size "$SIZE" --samples "$SAMPLES" --no-dither --quiet --outputs mask,orm)
for entry in "${FIXTURES[@]}"; do
    read -r name source <<<"$entry"
    dir="$source"
    if [ "$source" = generate ]; then
        dir="$tmp/mesh-$name"
        "$FIXTURES_BIN" "$name" "$dir" >/dev/null
    fi
    echo "update-golden: $name ($SIZE x $SIZE, $SAMPLES samples, ${#NOISE_SEEDS[@]} noise seeds)" >&2
    timeout 600 "$MASKBAKE" bake --low "$dir/low.obj" --high "$dir/high.ply" "${bake_args[@]}" \
        --seed 0 --out "$tmp/$name-0"
    rm -rf "$golden/$name"
    mkdir -p "$golden/$name"
    cp "$tmp/$name-0/mask.png" "$tmp/$name-0/orm.png" "$golden/$name/"
    for s in "${NOISE_SEEDS[@]}"; do
        timeout 600 "$MASKBAKE" bake --low "$dir/low.obj" --high "$dir/high.ply" "${bake_args[@]}" \
            --seed "$s" --out "$tmp/$name-$s"
        mkdir -p "$tmp/$name-$s-images"
        cp "$tmp/$name-$s/mask.png" "$tmp/$name-$s/orm.png" "$tmp/$name-$s-images/"
        # Exit 1 (over the default limit of equality) is the expected answer here.
        "$MASKBAKE" compare "$golden/$name" "$tmp/$name-$s-images" --json >"$tmp/$name-$s.json" || [ $? -eq 1 ]
    done
done

python3 - "$golden/golden.json" "$tmp" "$SIZE" "$SAMPLES" "$SIGMAS" "$RMSE_FLOOR" "$BIAS_FLOOR" \
    "${NOISE_SEEDS[*]}" "${FIXTURES[@]}" <<'PY'
import json, statistics, sys
out, tmp, size, samples, sigmas, rmse_floor, bias_floor, seeds = sys.argv[1:9]
seeds = [int(s) for s in seeds.split()]
sigmas, rmse_floor, bias_floor = float(sigmas), float(rmse_floor), float(bias_floor)
doc = {
    "about": "written by scripts/update-golden.sh; read by tests/cli_golden.sh",
    "bake": ["--size", size, "--samples", samples, "--no-dither", "--seed", "0", "--outputs", "mask,orm"],
    "noise_seeds": seeds, "sigmas": sigmas, "rmse_floor": rmse_floor, "bias_floor": bias_floor,
    "fixtures": {},
}
for entry in sys.argv[9:]:
    name, source = entry.split()
    rmse, bias = [], []
    for s in seeds:
        j = json.load(open(f"{tmp}/{name}-{s}.json"))
        chans = [c for f in j["files"] for c in f["channels"]]
        assert all(f["status"] in ("pass", "fail") for f in j["files"]), j
        rmse.append(max(c["rmse"] for c in chans))
        bias.append(max((c["bias"] for c in chans), key=abs))
    m_r, sd_r = statistics.mean(rmse), statistics.stdev(rmse)
    m_b, sd_b = statistics.mean(bias), statistics.stdev(bias)
    doc["fixtures"][name] = {
        "meshes": source,
        "noise": {"rmse": rmse, "bias": bias, "rmse_mean": m_r, "rmse_sd": sd_r,
                  "bias_mean": m_b, "bias_sd": sd_b},
        "max_rmse": max(m_r + sigmas * sd_r, rmse_floor),
        "max_bias": max(abs(m_b) + sigmas * sd_b, bias_floor),
    }
    f = doc["fixtures"][name]
    print(f"update-golden: {name}: seed-to-seed RMSE {m_r:.5f} +- {sd_r:.5f}, bias {m_b:+.6f} +- {sd_b:.6f}"
          f" -> --max-rmse {f['max_rmse']:.5f} --max-bias {f['max_bias']:.5f}", file=sys.stderr)
with open(out, "w") as fh:
    json.dump(doc, fh, indent=2)
    fh.write("\n")
PY
du -b "$golden"/*/*.png >&2
echo "update-golden: wrote $golden" >&2
