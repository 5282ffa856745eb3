#!/usr/bin/env bash
# Builds the decoder library (format/, which needs only common/ headers) and the C shim
# (src/nmsh_wasm.cpp) into dist/nmsh_decoder.wasm with Debian's emscripten. A standalone
# reactor module: it imports two functions, so nmsh.js instantiates it without emscripten's
# JS glue. -ffp-contract=off as in the native build: the reconstruction is normative.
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
mkdir -p dist
out=dist/nmsh_decoder.wasm
srcs=("$root"/format/*.cpp src/nmsh_wasm.cpp)
# Rebuild only when a source or header changed.
if [[ -f $out ]] && [[ -z $(find "$root/format" "$root/common" src build.sh -newer "$out" -type f -print -quit) ]]; then
  exit 0
fi
emcc "${flags[@]}" "${srcs[@]}" -o "${out%.wasm}.tmp.wasm" --no-entry -sSTANDALONE_WASM -sALLOW_MEMORY_GROWTH=1 \
  -sMAXIMUM_MEMORY=4GB -sINITIAL_MEMORY=4MB -sFILESYSTEM=0 -sTOTAL_STACK=1MB
mv "${out%.wasm}.tmp.wasm" "$out"
echo "web: built $out ($(wc -c <"$out") bytes, $(gzip -9 -c "$out" | wc -c) gzipped)" >&2
