#!/usr/bin/env bash
# `voltune-display export-tf` and ParaView preset files given to --tf, as a
# user meets them: the file written, the round trip, FILE.json#Name, exit codes.
# Usage: export_tf_cli.sh PATH/TO/voltune-display
set -euo pipefail
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

grep -q -- "--range" <<< "$("$bin" export-tf --help)" || fail "export-tf --help does not mention --range"

# A voltune preset as a ParaView preset over a data range.
"$bin" export-tf --tf ct-bone --out "$tmp/out/ct-bone.json" --range=-1000,3000 >"$tmp/export.txt"
grep -q "ct-bone.json" "$tmp/export.txt" || fail "export-tf does not say where it wrote"
python3 - "$tmp/out/ct-bone.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert isinstance(j, list) and len(j) == 1, j
p = j[0]
assert p["Name"] == "ct-bone" and p["ColorSpace"] == "RGB", p
rgb, op = p["RGBPoints"], p["Points"]
assert len(rgb) == len(op) == 4 * 5, p
assert rgb[0] == -1000 and rgb[-4] == 3000, rgb
assert op[0::4] == rgb[0::4], (op, rgb)
assert all(m == 0.5 for m in op[2::4]) and all(s == 0 for s in op[3::4]), op
assert abs(rgb[4] - 0.0) < 1e-9 and abs(rgb[8] - 400) < 1e-9, rgb   # 0.25 and 0.35 of [-1000, 3000]
PY

# Back through --tf: exporting the exported file again gives the same file
# (positions already spanning the range map back exactly).
"$bin" export-tf --tf "$tmp/out/ct-bone.json" --out "$tmp/again.json" --range=-1000,3000 >/dev/null
python3 - "$tmp/out/ct-bone.json" "$tmp/again.json" <<'PY'
import json, sys
a, b = (json.load(open(f))[0] for f in sys.argv[1:])
for key in ("RGBPoints", "Points"):
    assert len(a[key]) == len(b[key]), key
    assert all(abs(x - y) <= 1e-9 for x, y in zip(a[key], b[key])), (key, a[key], b[key])
PY

# A ParaView file of several presets, one picked by name, rendered.
cat >"$tmp/presets.json" <<'JSON'
[
  {"ColorSpace": "RGB", "Name": "Grey Ramp", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
  {"ColorSpace": "Diverging", "Name": "Cool to Warm", "NanColor": [1, 1, 0], "DefaultMap": true,
   "RGBPoints": [0, 0.23137254902, 0.298039215686, 0.752941176471, 0.5, 0.865, 0.865, 0.865,
                 1, 0.705882352941, 0.0156862745098, 0.149019607843],
   "Points": [0, 0, 0.5, 0, 0.4, 0, 0.5, 0, 0.6, 0.6, 0.5, 0.3, 1, 0.8, 0.5, 0]}
]
JSON
"$bin" export-tf --tf "$tmp/presets.json#Cool to Warm" --out "$tmp/ctw.json" --name CtW >"$tmp/ctw.txt"
grep -q "'CtW'" "$tmp/ctw.txt" || fail "export-tf does not name the preset it wrote"
python3 - "$tmp/ctw.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))[0]
assert p["Name"] == "CtW" and p["ColorSpace"] == "RGB", p
xs = p["RGBPoints"][0::4]
assert xs[0] == 0 and xs[-1] == 1 and len(xs) > 3, xs      # Diverging resampled into RGB points
assert all(b > a for a, b in zip(xs, xs[1:])), xs
i = min(range(len(xs)), key=lambda k: abs(xs[k] - 0.5))
assert abs(xs[i] - 0.5) < 1e-12 and all(abs(c - 0.865) < 5e-5 for c in p["RGBPoints"][4 * i + 1:4 * i + 4]), p
PY
"$bin" render --volume ml:16 --tf "$tmp/presets.json#Cool to Warm" --width 32 --height 24 --out "$tmp/ctw.png" \
  >/dev/null || fail "render --tf FILE.json#Name failed"
[ -s "$tmp/ctw.png" ] || fail "render --tf FILE.json#Name wrote no image"

# Bad input: exit code 2 and a message naming the file and what was wrong.
expect_bad() {
  local what=$1; shift
  set +e
  err=$("$bin" "$@" 2>&1 >/dev/null)
  rc=$?
  set -e
  [ $rc -eq 2 ] || fail "expected exit 2 for $*, got $rc: $err"
  grep -qF -- "$what" <<<"$err" || fail "message for $* does not name '$what': $err"
}
echo '[{"Name": "b", "RGBPoints": [0, 0, 0, 0, 1, 1, 1]}]' >"$tmp/bad.json"
expect_bad "bad.json: preset 'b': RGBPoints holds 7 numbers" render --volume ml:8 --tf "$tmp/bad.json" --out "$tmp/b.png"
expect_bad "bad.json: preset 'b': RGBPoints holds 7 numbers" export-tf --tf "$tmp/bad.json" --out "$tmp/b.json"
echo '[]' >"$tmp/empty.json"
expect_bad "empty.json: a ParaView preset file must hold at least one preset" export-tf --tf "$tmp/empty.json" --out "$tmp/b.json"
expect_bad "no preset named 'Nope'" export-tf --tf "$tmp/presets.json#Nope" --out "$tmp/b.json"
expect_bad "no preset named 'Nope'" render --volume ml:8 --tf "$tmp/presets.json#Nope" --out "$tmp/b.png"
expect_bad "--range" export-tf --tf ml --out "$tmp/b.json" --range 1,x
expect_bad "data range [5, 5]" export-tf --tf ml --out "$tmp/b.json" --range 5,5
expect_bad "is a directory" export-tf --tf ml --out "$tmp/out"
expect_bad "--out" export-tf --tf ml
expect_bad "neither a readable file nor a preset" export-tf --tf "$tmp/missing.json" --out "$tmp/b.json"
[ ! -e "$tmp/b.json" ] || fail "a failed export left $tmp/b.json behind"
echo "export-tf CLI: all checks passed"
