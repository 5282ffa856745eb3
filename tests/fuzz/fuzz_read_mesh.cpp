// libFuzzer target for one mesh reader, chosen at compile time by NMSH_FUZZ_FORMAT
// (Ply, Obj, Off, Stl): tests/fuzz/CMakeLists.txt builds fuzz_read_ply, fuzz_read_obj,
// fuzz_read_off and fuzz_read_stl from this file. Seeds: tests/fuzz/corpus/<format>/.
#include "tests/fuzz/fuzz_read_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  nmsh::fuzz::fuzz_read(nmsh::MeshFormat::NMSH_FUZZ_FORMAT, data, size);
  return 0;
}
