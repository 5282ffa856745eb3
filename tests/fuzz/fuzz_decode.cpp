// libFuzzer target: the whole decoder API (peek, one-shot at two levels, streaming in
// random pieces) on one input; see fuzz_harness.h for the input layout and checks.
#include "tests/fuzz/fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  nmsh::fuzz::fuzz_one(data, size);
  return 0;
}
