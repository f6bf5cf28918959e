# tests/cli/common.sh, sourced by the CLI tests after they set $vkprt and $src: a private $tmp (removed on exit)
# with the bake cache inside it, $python (tests/cli/python.sh), fail(), and expect_error().
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export XDG_CACHE_HOME=$tmp/xdg-cache # bakes cache into it; keep them out of the user's home
source "$src/tests/cli/python.sh"    # $python, with numpy and Pillow; image_check.py on its path
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_error STATUS NEEDLE ARGS...: vkprt ARGS exits with STATUS and prints exactly one line on stderr, which
# contains NEEDLE. With EXPECT_ERROR_WARNINGS=1, lines "vkprt: warning: ..." beside it are allowed (a changed
# scene's cache is stale, and says so).
expect_error() {
  local want=$1 needle=$2; shift 2
  "$vkprt" "$@" >"$tmp/out" 2>"$tmp/all"
  local got=$?
  if [[ ${EXPECT_ERROR_WARNINGS:-0} == 1 ]]; then grep -v '^vkprt: warning: ' "$tmp/all" >"$tmp/err"
  else cp "$tmp/all" "$tmp/err"; fi
  [[ $got -eq $want ]] || fail "vkprt $* exited $got, expected $want"
  [[ $(wc -l <"$tmp/err") -eq 1 ]] || fail "vkprt $* printed $(wc -l <"$tmp/err") lines on stderr: $(cat "$tmp/err")"
  grep -qF -- "$needle" "$tmp/err" || fail "vkprt $*: stderr lacks '$needle': $(cat "$tmp/err")"
}
