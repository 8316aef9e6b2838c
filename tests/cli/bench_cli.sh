#!/usr/bin/env bash
# `voltune-display bench` and scripts/bench_tables.py as scripts/bench.sh
# uses them: composable variants, what each compiles to, the JSON the tables
# are written from, and clear errors. A plumbing test: no timing is asserted.
# Usage: bench_cli.sh PATH/TO/voltune-display PROJECT_SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" bench --volume ml:32 --width 40 --height 32 --repeat 1 \
  --variants all,paper,no-ess-grid+central,no-skip+no-counters,split-loop,row-lanes --json "$tmp/b.json" --validate \
  >"$tmp/b.md"
grep -q "^| paper | shading+ert+ess+adaptive+counters |" "$tmp/b.md" || fail "paper is not the paper's variant: $(cat "$tmp/b.md")"
grep -q "^| no-ess-grid+central | shading+ert+ess+adaptive+opacityTable+counters |" "$tmp/b.md" || fail "modifiers do not combine"
grep -q "^# memory: volume 0.0 MiB, precomputed gradients 0.1 MiB" "$tmp/b.md" || fail "memory line missing: $(head -5 "$tmp/b.md")"

# The tables land between the markers and nowhere else.
printf 'before\n<!-- bench:begin -->\nold\n<!-- bench:end -->\nafter\n' >"$tmp/doc.md"
/usr/bin/python3 "$src/scripts/bench_tables.py" --doc "$tmp/doc.md" --repeat 1 "$tmp/b.json"
python3 - "$tmp/doc.md" "$tmp/b.json" <<'PY'
import json, sys
doc = open(sys.argv[1]).read()
j = json.load(open(sys.argv[2]))
assert doc.startswith("before\n<!-- bench:begin -->\n") and doc.endswith("<!-- bench:end -->\nafter\n"), doc
assert "old" not in doc, doc
names = [v["name"] for v in j["variants"]]
assert names == ["all", "paper", "no-ess-grid+central", "no-skip+no-counters", "split-loop", "row-lanes"], names
for v in j["variants"]:
    assert f"| {v['name']} | {v['compiled']} |" in doc, v["name"]
    assert v["time_ms"] > 0 and len(v["time_ms_frames"]) == 1, v
# The grid never changes what is composited with the x n rule off; counters give the samples.
by = {v["name"]: v for v in j["variants"]}
assert by["no-skip+no-counters"]["samples"] is None
assert by["all"]["samples"] > 0 and by["all"]["non_empty"] > 0
assert j["memory"]["gradient_bytes"] == 32 ** 3 * 4, j["memory"]
PY

# Bad input: a message naming it, exit code 2.
set +e
"$bin" bench --volume ml:32 --width 8 --height 8 --repeat 1 --variants all+bogus >/dev/null 2>"$tmp/err"; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "unknown variant exit code $rc"
grep -q "unknown bench variant 'bogus'" "$tmp/err" || fail "unknown variant message: $(cat "$tmp/err")"
printf 'no markers\n' >"$tmp/plain.md"
if /usr/bin/python3 "$src/scripts/bench_tables.py" --doc "$tmp/plain.md" --repeat 1 "$tmp/b.json" 2>"$tmp/err2"; then
  fail "bench_tables.py accepted a document without markers"
fi
grep -q "has no '<!-- bench:begin -->'" "$tmp/err2" || fail "bench_tables.py message: $(cat "$tmp/err2")"
# bench-refine: every stride's passes end on the reference (exit 0, JSON says so); bad strides exit 2.
"$bin" bench-refine --volume ml:32 --width 37 --height 29 --repeat 1 --strides 1,3,8 --validate \
  --json "$tmp/refine.json" >"$tmp/refine.md"
/usr/bin/python3 - "$tmp/refine.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert [s["stride"] for s in j["strides"]] == [1, 3, 8], j
assert all(s["exact"] for s in j["strides"]), j
assert j["reference_time_ms"] > 0 and all(s["passes_time_ms"] > 0 for s in j["strides"]), j
PY
grep -q "| 8 | 64 |" "$tmp/refine.md" || fail "bench-refine table: $(cat "$tmp/refine.md")"
set +e
"$bin" bench-refine --volume ml:32 --width 8 --height 8 --strides 2,9 >/dev/null 2>"$tmp/err3"; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "bench-refine bad stride exit code $rc"
grep -q "'9' is not a stride in 1..8" "$tmp/err3" || fail "bench-refine message: $(cat "$tmp/err3")"
echo "bench CLI: ok"
