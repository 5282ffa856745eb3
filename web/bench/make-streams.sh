#!/usr/bin/env bash
# Makes the benchmark's streams in build/web-bench/ (generated, not committed): horse and
# igea from /work/shared/corpus (or $NMSH_BENCH_CORPUS) with the native nmenc at about
# 70 dB (--target-psnr 70), and with draco_encoder -cl 10 at the qp whose PSNR is nearest
# 70 dB; both PSNRs measured with nmdist. Reuses files already made.
set -euo pipefail
cd "$(dirname "$0")/../.."
corpus=${NMSH_BENCH_CORPUS:-/work/shared/corpus}
out=${NMSH_BENCH_DIR:-build/web-bench}
mkdir -p "$out"
psnr() { build/nmdist "$1" "$2" --samples 300000 --no-validate --json -q | python3 -c 'import json,sys; print(json.load(sys.stdin)["psnr"])'; }
entries=()
for m in horse igea; do
  src=$corpus/$m.ply
  [[ -f $out/$m.nmsh ]] || nice build/nmenc "$src" --target-psnr 70 -o "$out/$m.nmsh" -f
  [[ -f $out/$m.nmsh.ply ]] || build/nmdec "$out/$m.nmsh" -o "$out/$m.nmsh.ply"
  np=$(psnr "$src" "$out/$m.nmsh.ply")
  best=""; bestd=1e9
  for qp in 8 9 10 11; do
    [[ -f $out/$m-qp$qp.drc ]] || nice draco_encoder -i "$src" -o "$out/$m-qp$qp.drc" -qp $qp -cl 10 >/dev/null
    [[ -f $out/$m-qp$qp.ply ]] || draco_decoder -i "$out/$m-qp$qp.drc" -o "$out/$m-qp$qp.ply" >/dev/null
    p=$(psnr "$src" "$out/$m-qp$qp.ply")
    d=$(python3 -c "print(abs($p - 70))")
    if python3 -c "import sys; sys.exit(0 if $d < $bestd else 1)"; then best=$qp; bestd=$d; bp=$p; fi
  done
  echo "web-bench: $m nmsh $(stat -c %s "$out/$m.nmsh") B at $np dB; draco qp $best $(stat -c %s "$out/$m-qp$best.drc") B at $bp dB" >&2
  entries+=("{\"name\": \"$m\", \"nmsh\": \"$m.nmsh\", \"nmshPsnr\": $np, \"drc\": \"$m-qp$best.drc\", \"qp\": $best, \"dracoPsnr\": $bp}")
done
(IFS=,; echo "[${entries[*]}]") > "$out/streams.json"
