// Helpers the encoder tests share: prepare a file and encode it, failing the test case
// with the pipeline's message otherwise.
#pragma once
#include <doctest/doctest.h>

#include <string>

#include "codec/encode/encoder.h"
#include "codec/param/maps_simplify.h"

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

// A shortcut changed only the work: with and without it the input is coded as its own
// base, in the same file.
inline void check_same_input_base_file(const EncodeResult& with, const EncodeResult& without) {
  CHECK(with.input_base);
  CHECK(without.input_base);
  CHECK(with.bytes == without.bytes);
}

// Two simplifications gave the same base, map and feature edges (the thread count, a
// resumed run).
inline void check_same(const SimplifyResult& a, const SimplifyResult& b) {
  CHECK(a.base.positions == b.base.positions);
  CHECK(a.base.triangles == b.base.triangles);
  CHECK(a.origin == b.origin);
  CHECK(a.constrained == b.constrained);
  CHECK(a.base_feature_edges == b.base_feature_edges);
  CHECK(a.feature_edges == b.feature_edges);
  CHECK(a.rounds == b.rounds);
  REQUIRE(a.params.size() == b.params.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.params.size(); ++i) differ += a.params[i].face != b.params[i].face || a.params[i].b != b.params[i].b;
  CHECK(differ == 0);
}

}  // namespace nmsh::test
