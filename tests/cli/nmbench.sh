#!/usr/bin/env bash
# nmbench CLI: a tiny run on corpus/fandisk.obj (one nmenc --target-psnr point, one -q point,
# 2 oracle-grid qualities, 3 Draco settings) writes every output with the documented columns,
# one row per setting; errors are one line.
# usage: nmbench.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
source "$(dirname "$0")/lib/common.sh"
cli_setup nmbench fandisk.obj

# 1. Smoke run: 2 qualities x 1 level count, Draco qp 7, 8 and 11 at cl 10.
if "$tool" "$mesh" --quick --targets 61 --q-sweep 40 --rates 30,60 --draco-qp 7,8,11 --samples 20000 --out "$tmp/out" \
    >"$tmp/stdout" 2>"$tmp/stderr"; then
  for f in results.csv results.json summary.csv summary.json summary.md fandisk.svg; do
    [ -s "$tmp/out/$f" ] || fail "missing output $f"
  done
  python3 - "$tmp/out" <<'PY' || fail "output check"
import csv, json, math, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "results.csv"))))
want = ["mesh", "codec", "setting", "input_vertices", "input_triangles", "levels", "quality", "draco_qp",
        "draco_cl", "bytes", "bits_per_vertex", "rms_pct_diag", "hausdorff_pct_diag", "psnr_db", "encode_s",
        "decode_s", "decode_tris_per_s", "out_vertices", "out_triangles", "error"]
got = list(rows[0].keys())
assert got == want, "columns %s" % got
codecs = sorted(r["codec"] for r in rows)
assert codecs == ["draco-cl10", "draco-cl10", "draco-cl10", "nmsh", "nmsh", "nmsh-auto", "nmsh-param", "nmsh-q"], codecs
auto = [r for r in rows if r["codec"] == "nmsh-auto"][0]
assert auto["setting"].startswith("target 61 dB: L") and "trials" in auto["setting"], auto
assert auto["error"] or float(auto["psnr_db"]) > 60.5, auto  # reached (measured with other samples), or said why not
param = [r for r in rows if r["codec"] == "nmsh-param"][0]
assert float(param["encode_s"]) > 0 and int(param["out_vertices"]) > 3 and int(param["levels"]) >= 1, param
rows = [r for r in rows if r["codec"] != "nmsh-param"]
assert sorted(r["quality"] for r in rows if r["codec"] == "nmsh") == ["30", "60"]
assert sorted(r["setting"] for r in rows if r["codec"].startswith("draco")) == ["qp11 cl10", "qp7 cl10", "qp8 cl10"]
for r in rows:
    assert r["mesh"] == "fandisk" and r["input_vertices"] == "6475" and r["input_triangles"] == "12946", r
    if r["codec"].startswith("nmsh") and r["error"]:
        continue  # an encoder failure is recorded, not fatal
    assert r["error"] == "", r
    b, bpv = int(r["bytes"]), float(r["bits_per_vertex"])
    assert b > 0 and abs(bpv - 8.0 * b / 6475) < 1e-3 * bpv, r
    rms, haus, psnr = float(r["rms_pct_diag"]), float(r["hausdorff_pct_diag"]), float(r["psnr_db"])
    assert 0 < rms <= haus, r
    assert abs(psnr - 20 * math.log10(100 / rms)) < 1e-3, r  # PSNR is of the RMS in % of the diagonal
    assert float(r["encode_s"]) > 0 and float(r["decode_s"]) > 0 and float(r["decode_tris_per_s"]) > 0, r
    if r["codec"].startswith("draco"):
        # Draco keeps the counts; more quantization bits: larger and more accurate.
        assert r["out_vertices"] == "6475" and r["out_triangles"] == "12946", r
dr = {r["draco_qp"]: r for r in rows if r["codec"] == "draco-cl10"}
assert int(dr["11"]["bytes"]) > int(dr["8"]["bytes"]) and float(dr["11"]["psnr_db"]) > float(dr["8"]["psnr_db"]) + 10
top = json.load(open(os.path.join(d, "results.json")))
assert len(top["rows"]) == len(rows) + 1 and top["command"].startswith("nmbench") and top["date"]
s = json.load(open(os.path.join(d, "summary.json")))
assert len(s) == 1 and s[0]["mesh"] == "fandisk"
for k in ("bd_rate_pct", "size_ratio_at_60db", "size_ratio_at_70db", "size_ratio_at_80db", "param_s",
          "oracle_bd_rate_pct", "oracle_size_ratio_at_70db", "targets", "targets_reached"):
    assert k in s[0], k
# Maximum error: nmenc's file within 2 dB of 60 dB, its Hausdorff distance over Draco's
# interpolated (log-linear) at its PSNR between the qp settings around it.
assert not auto["error"] and abs(float(auto["psnr_db"]) - 60) <= 2, auto
p = float(auto["psnr_db"])
c = sorted((float(r["psnr_db"]), float(r["hausdorff_pct_diag"])) for r in dr.values())
(p0, h0), (p1, h1) = [(a, b) for a, b in zip(c, c[1:]) if a[0] <= p <= b[0]][0]
t = (p - p0) / (p1 - p0)
want = float(auto["hausdorff_pct_diag"]) / math.exp((1 - t) * math.log(h0) + t * math.log(h1))
got = s[0]["hausdorff_ratio_at_60db"]
assert abs(got - want) <= 1e-6 * want, (got, want)
assert s[0]["hausdorff_ratio_at_70db"] is None  # no file near 70 dB
assert "## Maximum error" in open(os.path.join(d, "summary.md")).read()
svg = open(os.path.join(d, "fandisk.svg")).read()
assert svg.startswith("<?xml") and svg.rstrip().endswith("</svg>") and "Draco -cl 10" in svg and "K&amp;G" in svg
PY
  grep -q '^fandisk ' "$tmp/stdout" || fail "stdout table has no fandisk row"
  grep -q '^median ' "$tmp/stdout" || fail "stdout table has no median row"
else
  fail "smoke run exited non-zero: $(tail -3 "$tmp/stderr")"
fi

# 1b. --from-csv rebuilds the same summary from the CSV alone (no measuring).
if "$tool" --from-csv "$tmp/out/results.csv" --out "$tmp/re" --quiet >"$tmp/stdout_re" 2>"$tmp/stderr_re"; then
  python3 - "$tmp/out/summary.json" "$tmp/re/summary.json" <<'PY' || fail "--from-csv summary differs"
import json, sys
a, b = (json.load(open(p))[0] for p in sys.argv[1:3])
a.pop("path"); b.pop("path")
for k in a:
    if isinstance(a[k], float):
        assert abs(a[k] - b[k]) <= 1e-6 * max(1, abs(a[k])), (k, a[k], b[k])
    else:
        assert a[k] == b[k], (k, a[k], b[k])
assert a.keys() == b.keys()
PY
  diff <(sed -n '/^mesh /,/^median/p' "$tmp/stdout") <(sed -n '/^mesh /,/^median/p' "$tmp/stdout_re") >/dev/null \
    || fail "--from-csv table differs"
else
  fail "--from-csv exited non-zero: $(cat "$tmp/stderr_re")"
fi
check_csv_error() { "$tool" --from-csv "$1" --out "$tmp/re2" >/dev/null 2>"$tmp/err_csv"; [ $? -eq 1 ] && grep -q '^nmbench: error: ' "$tmp/err_csv" || fail "bad CSV $1 accepted"; }
printf 'a,b\n1,2\n' >"$tmp/bad.csv"
check_csv_error "$tmp/bad.csv"
head -c 300 "$tmp/out/results.csv" >"$tmp/cut.csv"
check_csv_error "$tmp/cut.csv"

# 2. A folder with a broken mesh among good ones: the broken one is a recorded error, the run goes on.
mkdir -p "$tmp/dir"
cp "$src/corpus/fandisk.obj" "$tmp/dir/a.obj"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n' >"$tmp/dir/b.ply"
if "$tool" "$tmp/dir" --quick --targets 60 --q-sweep none --rates 40 --draco-qp 10 --samples 10000 --no-svg --out "$tmp/out2" --quiet \
    >"$tmp/stdout2" 2>"$tmp/stderr2"; then
  grep -q '^b,input,read,' "$tmp/out2/results.csv" || fail "broken mesh has no error row"
  grep -q '^a,draco-cl10,' "$tmp/out2/results.csv" || fail "good mesh has no Draco row"
  [ ! -s "$tmp/stderr2" ] || fail "--quiet printed on stderr: $(cat "$tmp/stderr2")"
else
  fail "folder run exited non-zero: $(cat "$tmp/stderr2")"
fi

# 3. Errors: one line on stderr starting with "nmbench: error:", exit 1.
check_error "missing input" "no_such.ply" "$tmp/no_such.ply" --out "$tmp/o3"
check_error "bad quality" "--rates" "$mesh" --rates 30,200 --out "$tmp/o3"
check_error "bad target" "--targets" "$mesh" --targets 60,-1 --out "$tmp/o3"
check_error "bad level" "--levels" "$mesh" --levels autox --out "$tmp/o3"
check_error "bad qp" "--draco-qp" "$mesh" --draco-qp 8.5 --out "$tmp/o3"
check_error "unknown option" "--frobnicate" "$mesh" --frobnicate
check_error "missing value" "--runs" "$mesh" --runs

# 4. --help: stdout, exit 0, every option.
help=$("$tool" --help) || fail "--help exit non-zero"
for opt in --from-csv --oracle-from --targets --q-sweep --out --rates --levels --method --draco-qp --draco-cl --runs --samples --quick --no-svg -v --quiet --help; do
  echo "$help" | grep -qF -- "$opt" || fail "--help does not list $opt"
done

if [ $failures -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "nmbench CLI: all checks passed"
