// Helpers the encoder tests share: prepare a file and encode it, failing the test case
// with the pipeline's message otherwise.
#pragma once
#include <doctest/doctest.h>

#include <string>

#include "codec/encode/encoder.h"

namespace nmsh::test {

inline PreparedInput prepare(const std::string& path, const PrepareOptions& po = {}) {
  PreparedInput in;
  std::string err;
  REQUIRE_MESSAGE(prepare_input(path, po, &in, &err), err);
  return in;
}

inline EncodeResult encode(const PreparedInput& in, const EncodeOptions& opt) {
  EncodeResult r;
  std::string err;
  REQUIRE_MESSAGE(encode_mesh(in, opt, &r, &err), err);
  return r;
}

}  // namespace nmsh::test
