#!/usr/bin/env bash
# textured_scan.sh - a textured scan's own roughness and metallic maps baked into a mask map:
# Khronos' DamagedHelmet (CC BY 4.0; not committed, see docs/testing.md) onto a decimation of
# itself that keeps its UVs (bench/decimate --uv keep), with smoothness from
# `invert(material.roughness)` and metallic from `material.metallic`. The low poly's UVs are
# the high poly's, so each baked texel has the texture's texel at the same UV as its reference:
# the metallicRoughness image box-filtered to the bake's size (oiiotool). Prints, over the
# covered texels, the means of the baked roughness (1 - the mask map's A) and metallic (its R)
# beside the reference's G and B, their correlation and RMSE, and the bake's seconds; for each
# projection rule, and for the high poly baked onto itself (its own UVs: the lookups alone); then
# its normal map through the normal pass (the helmet onto itself, with and without the map), its
# occlusion texture as the mask map's AO, and the peak memory its textures add against the
# memory budget's estimate of them.
#
#   [MB_LOW_TRIANGLES=3000] [MB_RULES="cage-first nearest"] bash bench/textured_scan.sh ASSETS OUT [SIZE] [FOOTPRINT]
#
# ASSETS holds DamagedHelmet.glb (as bench/real_assets.sh reads it); without it the script says
# so and exits 0. The bake reads the GLB's embedded images; the metallicRoughness one is also
# written out as a file for oiiotool.
set -euo pipefail
assets=${1:?ASSETS folder}
out=${2:?OUT folder}
size=${3:-512}
footprint=${4:-16}
triangles=${MB_LOW_TRIANGLES:-3000}
build=${MB_BUILD_DIR:-build}
src=$assets/DamagedHelmet.glb
[ -f "$src" ] || { echo "DamagedHelmet: $src missing, skipped"; exit 0; }
mkdir -p "$out"
python3 - "$src" "$out" <<'PY'
import json, os, struct, sys
src, out = sys.argv[1:3]
data = open(src, "rb").read()
json_len = struct.unpack_from("<I", data, 12)[0]
doc = json.loads(data[20:20 + json_len])
bin_at = 20 + json_len + 8
blob = data[bin_at:bin_at + struct.unpack_from("<I", data, 20 + json_len)[0]]
material = doc["materials"][0]
def save(texture, stem):  # a texture's image as a file, for oiiotool; its name in OUT/<stem>_image
    image = doc["images"][doc["textures"][texture["index"]]["source"]]
    view = doc["bufferViews"][image["bufferView"]]
    name = stem + "." + ("png" if image["mimeType"] == "image/png" else "jpg")
    start = view.get("byteOffset", 0)
    open(os.path.join(out, name), "wb").write(blob[start:start + view["byteLength"]])
    open(os.path.join(out, stem + "_image"), "w").write(name)
save(material["pbrMetallicRoughness"]["metallicRoughnessTexture"], "mr")
save(material["normalTexture"], "normal")
save(material["occlusionTexture"], "occlusion")
# and the helmet without its normal map
del material["normalTexture"]
text = json.dumps(doc).encode()
text += b" " * (-len(text) % 4)
blob += b"\0" * (-len(blob) % 4)
body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(blob), b"BIN\0") + blob
open(os.path.join(out, "no_normal_map.glb"), "wb").write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
PY
high=$src
[ -f "$out/low.obj" ] || "$build/bench/decimate" "$high" "$out/low.obj" --triangles "$triangles" --uv keep 2>>"$out/log"
oiiotool "$out/$(cat "$out/mr_image")" --ch 1,2 --resize:filter=box "${size}x${size}" -o "$out/reference.exr"
rules=${MB_RULES:-"cage-first nearest"}
for low in decimation self; do
    lowfile=$out/low.obj
    [ "$low" = self ] && lowfile=$high # the high poly as its own low: the lookups alone, no projection error
    for rule in $rules; do
        dir=$out/bake-$low-$rule
        start=$(date +%s.%N)
        "$build/maskbake" bake --low "$lowfile" --high "$high" --out "$dir" --size "$size" --ao 1 \
            --smoothness "invert(material.roughness)" --metallic material.metallic --outputs mask --channels-exr \
            --footprint-samples "$footprint" --projection "$rule" --no-dither --depth 16 --threads 2 --force \
            --quiet >>"$out/log" 2>&1
        seconds=$(echo "$(date +%s.%N) - $start" | bc)
        printf '%s, %s, %s², footprint %s: %.1f s\n' "$low" "$rule" "$size" "$footprint" "$seconds"
        echo "  roughness: $("$build/bench/texture_stats" "$dir/mask.png" '3!' "$out/reference.exr" 0 "$dir/coverage.exr")"
        echo "  metallic:  $("$build/bench/texture_stats" "$dir/mask.png" 0 "$out/reference.exr" 1 "$dir/coverage.exr")"
    done
done

# The helmet's normalTexture through the normal pass: the helmet baked onto itself (nearest) with
# its normal map and with a copy whose material has none. Over the covered texels where the bake
# without the map gives the flat normal (within 0.005 in X and Y: the projection met the texel's
# own surface), the normal map's X, Y, Z against the normalTexture box-filtered to the bake's size.
oiiotool "$out/$(cat "$out/normal_image")" --resize:filter=box "${size}x${size}" -o "$out/normal_reference.exr"
for variant in with without; do
    file=$high
    [ "$variant" = without ] && file=$out/no_normal_map.glb
    "$build/maskbake" bake --low "$file" --high "$file" --out "$out/normal-$variant" --size "$size" --ao 1 --metallic 0 \
        --outputs normal --channels-exr --projection nearest --no-dither --depth 16 --threads 2 --force --quiet \
        >>"$out/log" 2>&1
done
oiiotool "$out/normal-without/normal.png" --ch 0,1 --absdiffc 0.5 --maxchan --mulc -100 --addc 1 --clamp:min=0:max=1 \
    "$out/normal-without/coverage.exr" --ch 0 --mul -o "$out/normal_flat_mask.exr"
for variant in with without; do
    echo "helmet onto itself, nearest, $size², $variant its normal map ($(python3 -c "import json,sys; print(', '.join('%s %.2f s' % (p['name'], p['seconds']) for p in json.load(open(sys.argv[1]))['passes']))" "$out/normal-$variant/report.json")):"
    for c in 0 1 2; do
        echo "  normal $(echo XYZ | cut -c$((c + 1))): $("$build/bench/texture_stats" "$out/normal-$variant/normal.png" $c "$out/normal_reference.exr" $c "$out/normal_flat_mask.exr")"
    done
done

# The helmet's occlusionTexture as the mask map's AO (material.occlusion, no AO ray): the helmet
# onto itself, nearest, against the texture box-filtered to the bake's size, over the covered
# texels where the projection met the texel's own surface (the normal-map mask above).
oiiotool "$out/$(cat "$out/occlusion_image")" --ch 0 --resize:filter=box "${size}x${size}" -o "$out/occlusion_reference.exr"
"$build/maskbake" bake --low "$high" --high "$high" --out "$out/occlusion" --size "$size" --ao material.occlusion \
    --metallic 0 --smoothness 0.5 --outputs mask --channels-exr --projection nearest --no-dither --depth 16 --threads 2 \
    --force --quiet >>"$out/log" 2>&1
echo "helmet onto itself, nearest, $size², AO from its occlusion texture:"
echo "  occlusion: $("$build/bench/texture_stats" "$out/occlusion/mask.png" 1 "$out/occlusion_reference.exr" 0 "$out/normal_flat_mask.exr")"

# Texture memory: the helmet onto itself at 256², reading its occlusion, metallicRoughness,
# base colour and normal textures (mask and normal map), its occlusion texture alone, and none
# (constants, the detail mask from position.x so the high poly is still projected). The peak RSS they add
# (/usr/bin/time -v) beside the budget's estimate (bake/budget.h: each image read, width x
# height x channels x 4 bytes and a third for its MIP levels, of the sum at most the texture
# cache's 1 GiB beyond the largest image, and 100 MiB once for the texture system), from the
# images' headers (oiiotool).
if [ -x /usr/bin/time ]; then
    peak_kb() { # LABEL ARGS...: the bake's peak RSS in KiB
        local label=$1; shift
        /usr/bin/time -v "$build/maskbake" bake --low "$high" --high "$high" --out "$out/memory-$label" --size 256 \
            --projection nearest --no-dither --threads 2 --force --quiet "$@" 2>"$out/memory-$label.time" >>"$out/log"
        awk -F': ' '/Maximum resident/ {print $2}' "$out/memory-$label.time"
    }
    none=$(peak_kb none --ao 1 --metallic 0 --smoothness 0.5 --detail-mask position.x --outputs mask)
    one=$(peak_kb one --ao material.occlusion --metallic 0 --smoothness 0.5 --detail-mask position.x --outputs mask)
    four=$(peak_kb four --ao material.occlusion --metallic material.metallic --smoothness "invert(material.roughness)" \
        --detail-mask material.base-color.r --outputs mask,normal)
    estimate=$(python3 - "$src" "$out" <<'PY'
import json, os, struct, subprocess, sys
src, out = sys.argv[1:3]
data = open(src, "rb").read()
json_len = struct.unpack_from("<I", data, 12)[0]
doc = json.loads(data[20:20 + json_len])
bin_at = 20 + json_len + 8
m = doc["materials"][0]
slots = [m["occlusionTexture"], m["normalTexture"], m["pbrMetallicRoughness"]["baseColorTexture"],
         m["pbrMetallicRoughness"]["metallicRoughnessTexture"]]
images, largest, first = 0, 0, 0
for slot in slots:
    image = doc["images"][doc["textures"][slot["index"]]["source"]]
    view = doc["bufferViews"][image["bufferView"]]
    path = os.path.join(out, "memory_image.jpg")
    start = bin_at + view.get("byteOffset", 0)
    open(path, "wb").write(data[start:start + view["byteLength"]])
    w, h, c = (int(x) for x in subprocess.check_output(
        ["oiiotool", path, "--echo", "{TOP.width} {TOP.height} {TOP.nchannels}"], text=True).split()[-3:])
    level = w * h * c * 4
    images += level + level // 3
    largest = max(largest, level + level // 3)
    first = first or 100 * 2**20 + images
print(first // 1024, (100 * 2**20 + min(images, 1024 * 2**20 + largest)) // 1024)
PY
)
    read -r est_one est_four <<<"$estimate"
    awk -v none="$none" -v one="$one" -v four="$four" -v e1="$est_one" -v e4="$est_four" 'BEGIN {
        printf "texture memory, helmet onto itself 256², peak RSS reading none: %.1f MiB\n", none / 1024
        printf "  its occlusion texture: %.1f MiB added; estimate %.1f MiB (%.2f of it)\n",
               (one - none) / 1024, e1 / 1024, e1 / (one - none)
        printf "  its four textures: %.1f MiB added; estimate %.1f MiB (%.2f of it)\n",
               (four - none) / 1024, e4 / 1024, e4 / (four - none) }'
fi
