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
