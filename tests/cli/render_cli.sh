#!/usr/bin/env bash
# The render command as a user meets it: help, outputs, exit codes.
# Usage: render_cli.sh PATH/TO/voltune-display SHARED_DATA_DIR
set -euo pipefail
bin=$1
shared=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# --help documents every flag.
help=$("$bin" render --help)
for flag in --volume --raw-dims --raw-type --tf --width --height --tile --wall-size --camera \
            --sample-dist --image-factor --ert-threshold --no-ert --ess-factor --no-ess \
            --no-adaptive --no-shading --repeat --out --metrics --device --validate; do
  grep -q -- "$flag" <<<"$help" || fail "--help does not mention $flag"
done

# A render writes the PNG and a record with the promised fields.
"$bin" render --volume ml:32 --width 64 --height 48 --repeat 2 --validate \
  --out "$tmp/a.png" --metrics "$tmp/a.json" >"$tmp/out.txt"
[ -s "$tmp/a.png" ] || fail "no PNG written"
python3 - "$tmp/a.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for key in ["frame_ms", "frame_ms_min", "frame_ms_max", "time_ms", "variant", "params", "samples", "device"]:
    assert key in r, key
assert r["frames"] == 2, r["frames"]
assert r["frame_ms_min"] <= r["frame_ms"] <= r["frame_ms_max"]
assert r["params"]["sampleDist"] == 0.5
assert r["variant"] == "shading+pregrad+ert+ess+adaptive+essGrid+opacityTable+counters", r["variant"]
assert r["tile"] == [0, 0, 64, 48]
PY
grep -q "a.png" "$tmp/out.txt" || fail "does not say where it wrote"

# Quality against a reference: rendered once, then taken from the cache;
# comparing an image with itself gives +inf (written "inf") and MS-SSIM 1.
"$bin" render --volume ml:32 --width 48 --height 40 --sample-dist 2 --with-reference \
  --reference-cache "$tmp/cache" --reference-out "$tmp/ref.png" --out "$tmp/q.png" --metrics "$tmp/q.json" >/dev/null
"$bin" render --volume ml:32 --width 48 --height 40 --sample-dist 2 --with-reference \
  --reference-cache "$tmp/cache" --out "$tmp/q2.png" --metrics "$tmp/q2.json" >/dev/null
"$bin" render --volume ml:32 --width 48 --height 40 --compare-to "$tmp/ref.png" --no-ert --no-ess --gradients central \
  --out "$tmp/same.png" --metrics "$tmp/same.json" >/dev/null
python3 - "$tmp" <<'PY'
import json, sys, os
d = sys.argv[1]
q, q2, same = (json.load(open(os.path.join(d, n))) for n in ("q.json", "q2.json", "same.json"))
assert isinstance(q["psnr"], float) and 10 < q["psnr"] < 60, q["psnr"]
assert 0 < q["mssim"] <= 1, q["mssim"]
assert q["mssim_scales"] == 2, q["mssim_scales"]  # 48x40 fits two scales of an 11x11 window
assert q["reference"].startswith("cache:"), q["reference"]
assert q["reference_ms"] > 0
assert q2["reference"] == q["reference"] and q2["psnr"] == q["psnr"]
assert same["psnr"] == "inf", same["psnr"]
assert same["mssim"] == 1.0, same["mssim"]
assert len([f for f in os.listdir(os.path.join(d, "cache")) if f.endswith(".png")]) == 1
PY

# A tile of a wall, the shared scans, a transfer function file, a camera file.
echo '{"points": [[0, 0,0,0,0], [1, 1,1,1,0.4]]}' >"$tmp/tf.json"
echo '{"orbit": [120, 30, 1.2], "fovy": 40}' >"$tmp/cam.json"
"$bin" render --volume "$shared/headsq/quarter.nhdr" --tf "$tmp/tf.json" --camera "$tmp/cam.json" \
  --tile 32,0,32,64 --wall-size 96,64 --no-shading --out "$tmp/b.png" >/dev/null
"$bin" render --volume "$shared/mrhead/HeadMRVolume.mhd" --width 32 --height 32 --out "$tmp/c.png" >/dev/null

# Bad input: exit code 2 and a message naming what was wrong.
expect_bad() {
  local what=$1; shift
  set +e
  err=$("$bin" render "$@" --out "$tmp/bad.png" 2>&1 >/dev/null)
  rc=$?
  set -e
  [ $rc -eq 2 ] || fail "expected exit 2 for $*, got $rc"
  grep -q -- "$what" <<<"$err" || fail "message for $* does not name '$what': $err"
}
expect_bad "nonexistent.nrrd" --volume /tmp/nonexistent.nrrd
expect_bad "sampleDist" --sample-dist 0
expect_bad "imageFactor" --image-factor 0.5
expect_bad "ml:0" --volume ml:0
expect_bad "--tile" --tile 1,2,3 --wall-size 10,10
expect_bad "does not fit" --tile 5,0,10,10 --wall-size 10,10
expect_bad "orbit" --camera orbit:1
expect_bad "preset" --tf no-such-tf
expect_bad "--width" --width 0
expect_bad "--bogus" --bogus
expect_bad "raw" --volume "$tmp/tf.json.raw"
expect_bad "48x40" --width 64 --height 48 --compare-to "$tmp/ref.png"
expect_bad "reference-out" --reference-out "$tmp/r.png"
echo "render CLI: all checks passed"
