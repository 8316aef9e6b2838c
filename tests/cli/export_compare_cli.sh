#!/usr/bin/env bash
# `voltune-display export-volume` and `voltune-display compare` as a user
# meets them: outputs, round trip through the raw loader, figures, exit codes.
# Usage: export_compare_cli.sh PATH/TO/voltune-display
set -euo pipefail
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# --help documents the flags.
grep -q -- "--out" <<< "$("$bin" export-volume --help)" || fail "export-volume --help does not mention --out"
grep -q -- "--json" <<< "$("$bin" compare --help)" || fail "compare --help does not mention --json"

# export-volume: raw bytes and a sidecar the raw loader reads.
"$bin" export-volume --volume ml:32 --out "$tmp/vol/ml32.raw" >"$tmp/export.txt"
grep -q "ml32.raw" "$tmp/export.txt" || fail "export-volume does not say where it wrote"
[ "$(stat -c %s "$tmp/vol/ml32.raw")" -eq $((32 * 32 * 32)) ] || fail "ml:32 raw file is not 32768 bytes"
python3 - "$tmp/vol/ml32.raw.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["dims"] == [32, 32, 32], j
assert j["type"] == "uint8", j
assert j["spacing"] == [1.0, 1.0, 1.0], j
assert j["endian"] in ("little", "big"), j
assert j["value_range"] == [0.0, 255.0], j
assert j["source"] == "ml:32", j
PY

# Round trip: rendering the raw file gives exactly the image of the spec.
"$bin" render --volume ml:32 --width 64 --height 48 --validate --out "$tmp/spec.png" >/dev/null
"$bin" render --volume "$tmp/vol/ml32.raw" --tf ml --width 64 --height 48 --validate \
  --out "$tmp/raw.png" >/dev/null
cmp -s "$tmp/spec.png" "$tmp/raw.png" || fail "render of the exported raw file differs from the spec's"
# ... and so does a volume exported from the exported file (int16 and other
# types go through the same sidecar).
"$bin" export-volume --volume "$tmp/vol/ml32.raw" --out "$tmp/again.raw" >/dev/null
cmp -s "$tmp/vol/ml32.raw" "$tmp/again.raw" || fail "re-exported raw file differs"

# compare: an image against itself is identical (psnr inf, (MS-)SSIM 1).
"$bin" compare "$tmp/spec.png" "$tmp/raw.png" --json "$tmp/same.json" >"$tmp/same.txt"
grep -q "psnr" "$tmp/same.txt" && grep -q "mssim" "$tmp/same.txt" || fail "compare does not print psnr and mssim"
python3 - "$tmp/same.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["psnr"] == "inf", j
assert j["mssim"] == 1.0 and j["ssim"] == 1.0, j
assert j["width"] == 64 and j["height"] == 48, j
assert j["mssim_scales"] == 3 and j["mssim_reduced"] is True, j  # 64x48 fits three scales
PY

# A modified image: finite PSNR, MS-SSIM below 1; written here without any
# imaging library (stored zlib PNG), 5 scales fit at 200x180.
python3 - "$tmp" <<'PY'
import struct, sys, zlib, os
def png(path, w, h, pixel):
    raw = b"".join(b"\x00" + b"".join(bytes(pixel(x, y)) for x in range(w)) for y in range(h))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)  # 8-bit RGB
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
d = sys.argv[1]
base = lambda x, y: ((x * 5) % 256, (y * 3) % 256, ((x ^ y) * 7) % 256)
png(os.path.join(d, "base.png"), 200, 180, base)
png(os.path.join(d, "noisy.png"), 200, 180,
    lambda x, y: tuple(min(255, c + (40 if (x * 7 + y * 13) % 11 == 0 else 0)) for c in base(x, y)))
png(os.path.join(d, "small.png"), 100, 90, base)
PY
"$bin" compare "$tmp/noisy.png" "$tmp/base.png" --json "$tmp/noisy.json" >/dev/null
"$bin" compare "$tmp/base.png" "$tmp/base.png" --json "$tmp/base.json" >/dev/null
python3 - "$tmp/noisy.json" "$tmp/base.json" <<'PY'
import json, sys
n = json.load(open(sys.argv[1]))
b = json.load(open(sys.argv[2]))
assert isinstance(n["psnr"], float) and 10 < n["psnr"] < 60, n
assert 0 < n["mssim"] < 1 and 0 < n["ssim"] < 1, n
assert n["mssim_scales"] == 5 and n["mssim_reduced"] is False, n
assert b["psnr"] == "inf" and b["mssim"] == 1.0, b
PY

# Bad input: exit code 2 and a message naming what was wrong.
expect_bad() {
  local what=$1; shift
  set +e
  err=$("$bin" "$@" 2>&1 >/dev/null)
  rc=$?
  set -e
  [ $rc -eq 2 ] || fail "expected exit 2 for $*, got $rc"
  grep -q -- "$what" <<<"$err" || fail "message for $* does not name '$what': $err"
}
expect_bad "ml:0" export-volume --volume ml:0 --out "$tmp/bad.raw"
expect_bad "nonexistent.nrrd" export-volume --volume "$tmp/nonexistent.nrrd" --out "$tmp/bad.raw"
expect_bad "is a directory" export-volume --volume ml:8 --out "$tmp/vol"
expect_bad "base.png" export-volume --volume ml:8 --out "$tmp/base.png/x.raw"
expect_bad "bad.nrrd" export-volume --volume ml:8 --out "$tmp/bad.nrrd"
expect_bad "--out" export-volume --volume ml:8
expect_bad "missing.png" compare "$tmp/missing.png" "$tmp/base.png"
expect_bad "missing.png" compare "$tmp/base.png" "$tmp/missing.png"
expect_bad "ml32.raw.json" compare "$tmp/vol/ml32.raw.json" "$tmp/base.png"
expect_bad "small.png" compare "$tmp/base.png" "$tmp/small.png"
expect_bad "100x90" compare "$tmp/base.png" "$tmp/small.png"
expect_bad "B" compare "$tmp/base.png"
[ ! -e "$tmp/bad.raw" ] || fail "a failed export left $tmp/bad.raw behind"
echo "export-volume and compare CLI: all checks passed"
