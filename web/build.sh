#!/usr/bin/env bash
# Builds the decoder library (format/, which needs only common/ headers) and the C shim
# (src/nmsh_wasm.cpp) into two standalone reactor modules with Debian's emscripten (each
# imports a few functions, so nmsh.js instantiates it without emscripten's JS glue):
#   dist/nmsh_decoder.wasm     single-threaded, its own memory (works everywhere)
#   dist/nmsh_decoder_mt.wasm  imports a shared memory (atomics): nmsh.js runs a second
#                              instance in a helper Worker (format/decode_helper.h); needs
#                              SharedArrayBuffer, i.e. a cross-origin isolated page
# -ffp-contract=off as in the native build: the reconstruction is normative.
# Post-MVP features every current browser has (bulk memory for memcpy/memset, non-trapping
# float-to-int, sign extension); NMSH_WASM_SIMD=1 adds -msimd128, which measured no gain
# (web/README.md), so it is off.
set -euo pipefail
cd "$(dirname "$0")"
root=..
# -Wno-ignored-pragmas: clang has no '#pragma float_control' for wasm32 (common/strict_fp.h's
# contraction pragmas and -ffp-contract=off still apply, and WASM has no fused multiply-add).
flags=(-std=c++20 -O3 -ffp-contract=off -fno-rtti -I"$root" -Wall -Wextra -Wno-ignored-pragmas -mbulk-memory -mnontrapping-fptoint -msign-ext)
[[ ${NMSH_WASM_SIMD:-0} == 1 ]] && flags+=(-msimd128)
link=(--no-entry -sSTANDALONE_WASM -sALLOW_MEMORY_GROWTH=1 -sMAXIMUM_MEMORY=4GB -sINITIAL_MEMORY=4MB -sFILESYSTEM=0 -sTOTAL_STACK=1MB)
mkdir -p dist
srcs=("$root"/format/*.cpp src/nmsh_wasm.cpp)
build() {  # OUT EXTRA_FLAGS...
  local out=$1
  shift
  # Rebuild only when a source or header changed.
  if [[ -f $out ]] && [[ -z $(find "$root/format" "$root/common" src build.sh -newer "$out" -type f -print -quit) ]]; then
    return 0
  fi
  emcc "${flags[@]}" "$@" "${srcs[@]}" -o "${out%.wasm}.tmp.wasm" "${link[@]}" 2> >(grep -v "USE_PTHREADS\|-Wpthreads-mem-growth" >&2)
  mv "${out%.wasm}.tmp.wasm" "$out"
  echo "web: built $out ($(wc -c <"$out") bytes, $(gzip -9 -c "$out" | wc -c) gzipped)" >&2
}
build dist/nmsh_decoder.wasm
# The threaded build: its memory comes from nmsh.js (shared, so both instances see it).
# Only the decoder's instance allocates; the helper runs jobs on arrays sized beforehand.
build dist/nmsh_decoder_mt.wasm -matomics -DNMSH_WASM_THREADS -sIMPORTED_MEMORY -Wl,--shared-memory -Wl,--no-check-features
