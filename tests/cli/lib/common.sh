# Shared set-up of the CLI tests (sourced, not a test itself):
#   cli_setup TOOL MESH   sets $tool, $mesh, $tmp (removed at exit), $failures and fail().
cli_setup() {
  tool="$build/$1"
  mesh="$src/corpus/$2"
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  failures=0
  [ -x "$tool" ] || { echo "FAIL: $tool not built"; exit 1; }
  [ -f "$mesh" ] || { echo "FAIL: $mesh missing"; exit 1; }
}
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# check_error DESCRIPTION NEEDLE ARGS...: $tool ARGS must exit 1 with one line on stderr,
# "<tool>: error: ..." containing NEEDLE (may be empty), and print nothing on stdout.
check_error() {
  local what=$1 needle=$2 name
  shift 2
  name=$(basename "$tool")
  "$tool" "$@" >"$tmp/check_out" 2>"$tmp/check_err"
  local rc=$?
  [ $rc -eq 1 ] || fail "$what: exit $rc, want 1"
  [ "$(wc -l <"$tmp/check_err")" -eq 1 ] || fail "$what: stderr is not one line: $(cat "$tmp/check_err")"
  grep -q "^$name: error: " "$tmp/check_err" || fail "$what: no '$name: error:' prefix: $(cat "$tmp/check_err")"
  grep -qF -- "$needle" "$tmp/check_err" || fail "$what: message does not mention '$needle': $(cat "$tmp/check_err")"
  [ ! -s "$tmp/check_out" ] || fail "$what: printed to stdout"
}
