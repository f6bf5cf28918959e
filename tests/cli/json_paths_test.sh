#!/usr/bin/env bash
# tests/cli/json_paths_test.sh VKPRT SOURCE_DIR: every JSON vkprt prints or writes parses, and carries a path
# back exactly, when the path holds double quotes, backslashes, spaces and non-ASCII characters: bake --json,
# sh, bench --report, and a cache file's recorded scene through cache list --json (json::Writer).
set -u
vkprt=$1
src=$2
source "$src/tests/cli/common.sh" # $tmp, $python, fail

dir=$tmp/$'q"uo\\te d\\"ir \xc3\xa9\xe2\x82\xac \t tab'
mkdir -p "$dir" || { echo "FAIL: cannot make $dir"; exit 1; }
cp "$src/scenes/sphere_cube.gltf" "$src/scenes/sphere_cube.bin" "$dir/"
scene=$dir/sphere_cube.gltf
probe=$dir/$'pro"be\\ \xc3\xbc.hdr'
cp "$src/scenes/probes/lebombo_1k.hdr" "$probe"
script=$dir/$'scr"ipt\\.json'
cat >"$script" <<'JSON'
{"duration": 0.5, "events": [{"t": 0.1, "over": 0.2, "object": "Cube", "translate": [0.2, 0, 0]}]}
JSON

# check_json FILE KEY EXPECTED: FILE's last line (a .json file: the whole file) is JSON whose KEY (a dotted path)
# is EXPECTED (compared as text).
check_json() {
  "$python" - "$@" <<'PY' 2>"$tmp/py.err" || fail "$1 $2: $(tail -n 1 "$tmp/py.err")"
import json, sys
path, key, expected = sys.argv[1], sys.argv[2], sys.argv[3]
text = open(path, encoding="utf-8").read().strip().splitlines()
doc = json.loads(text[-1]) if not path.endswith(".json") else json.loads("\n".join(text))
value = doc
for part in key.split("."):
    value = value[int(part)] if isinstance(value, list) else value[part]
assert str(value) == expected, (key, value, expected)
PY
}

"$vkprt" bake "$scene" --validate --samples 16 --json --cache "$tmp/cache" >"$tmp/bake.out" 2>"$tmp/err" ||
  fail "bake --json: $(cat "$tmp/err")"
check_json "$tmp/bake.out" scene "$scene"

"$vkprt" sh "$probe" --bands 3 --validate >"$tmp/sh.out" 2>"$tmp/err" || fail "sh: $(cat "$tmp/err")"
check_json "$tmp/sh.out" probe "$probe"
"$vkprt" sh "$probe" --bands 3 --cpu >"$tmp/shcpu.out" 2>"$tmp/err" || fail "sh --cpu: $(cat "$tmp/err")"
check_json "$tmp/shcpu.out" probe "$probe"

report=$dir/$'rep"ort\\ \xc3\xa9.json'
"$vkprt" bench "$scene" --validate --script "$script" --samples 16 --width 64 --height 36 --frame-cap 0 \
  --fixed-step 0.05 --report "$report" >"$tmp/bench.out" 2>"$tmp/err" || fail "bench --report: $(cat "$tmp/err")"
check_json "$report" scene "$scene"
check_json "$report" script "$script"

"$vkprt" cache list --cache "$tmp/cache" --json >"$tmp/list.out" 2>"$tmp/err" || fail "cache list --json: $(cat "$tmp/err")"
check_json "$tmp/list.out" files.0.scene "$(cd "$dir" && pwd -P)/sphere_cube.gltf"
check_json "$tmp/list.out" files.0.state sound
check_json "$tmp/list.out" count 1
"$vkprt" cache clear --cache "$tmp/cache" --scene "$scene" >"$tmp/clear.out" 2>"$tmp/err" ||
  fail "cache clear --scene: $(cat "$tmp/err")"
grep -q "deleted 1 cache file" "$tmp/clear.out" || fail "cache clear --scene did not find the cache: $(cat "$tmp/clear.out")"

if [[ $failures -gt 0 ]]; then echo "$failures failure(s)"; exit 1; fi
echo "json paths: ok"
