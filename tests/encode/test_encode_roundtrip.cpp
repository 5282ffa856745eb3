// Closed loop end to end: what the decoder library rebuilds from the bytes is exactly
// what the encoder reconstructed, level by level, for every method.
#include <doctest/doctest.h>

#include <cstdio>

#include "codec/encode/encoder.h"
#include "codec/mesh/generators.h"
#include "common/mesh_io.h"
#include "format/nmsh_decoder.h"

using namespace nmsh;

TEST_CASE("decoded levels are bit-identical to the encoder's reconstruction") {
  PreparedInput in;
  std::string err;
  REQUIRE(prepare_input("zone-sphere:5", PrepareOptions{}, &in, &err));
  for (RemeshMethod m : {RemeshMethod::INM, RemeshMethod::VNM, RemeshMethod::VVM}) {
    EncodeOptions opt;
    opt.remesh.method = m;
    opt.remesh.levels = 4;
    opt.quality = 50;
    opt.fixed_quality = true;  // one encode: this is about bit-exactness, not rate
    EncodeResult res;
    REQUIRE(encode_mesh(in, opt, &res, &err));
    REQUIRE(res.remesh.levels.size() == 5);
    for (int l = 0; l <= 4; ++l) {
      Mesh decoded;
      std::string detail;
      REQUIRE(decode_nmsh(res.bytes.data(), res.bytes.size(), l, &decoded, nullptr, &detail) == NmshError::None);
      CHECK(decoded.triangles == res.remesh.levels[l].triangles);
      CHECK(decoded.positions == res.remesh.levels[l].positions);
    }
  }
}

TEST_CASE("higher quality gives a larger file and a smaller error") {
  PreparedInput in;
  std::string err;
  REQUIRE(prepare_input("zone-sphere:5", PrepareOptions{}, &in, &err));
  EncodeOptions lo, hi;
  lo.quality = 30;
  hi.quality = 80;
  lo.level_errors = hi.level_errors = true;
  EncodeResult a, b;
  REQUIRE(encode_mesh(in, lo, &a, &err));
  REQUIRE(encode_mesh(in, hi, &b, &err));
  CHECK(a.bytes.size() < b.bytes.size());
  CHECK(a.psnr < b.psnr);
}

TEST_CASE("target PSNR search reaches the target") {
  PreparedInput in;
  std::string err;
  REQUIRE(prepare_input("zone-sphere:5", PrepareOptions{}, &in, &err));
  EncodeOptions opt;
  opt.target_psnr = 60;
  opt.level_errors = true;
  EncodeResult r;
  REQUIRE(encode_mesh(in, opt, &r, &err));
  CHECK(r.psnr >= 60);
  CHECK(r.psnr < 66);  // and not far beyond it: the search minimizes size
}

TEST_CASE("on a real CAD mesh, PSNR rises with quality and low quality stays sane") {
  PreparedInput in;
  std::string err;
  REQUIRE(prepare_input(std::string(NMSH_CORPUS_DIR) + "/fandisk.obj", PrepareOptions{}, &in, &err));
  double prev_psnr = 0;
  size_t prev_bytes = 0;
  for (double q : {5.0, 25.0, 45.0}) {
    CAPTURE(q);
    EncodeOptions opt;
    opt.quality = q;
    opt.level_errors = true;
    EncodeResult r;
    REQUIRE(encode_mesh(in, opt, &r, &err));
    CHECK(r.psnr > 38);  // a broken stream or remesh lands far below (a few % Hausdorff)
    CHECK(r.psnr > prev_psnr - 0.3);
    CHECK(r.bytes.size() > prev_bytes);
    for (const Vec3& p : r.remesh.levels.back().positions) REQUIRE(is_finite(p));
    prev_psnr = r.psnr;
    prev_bytes = r.bytes.size();
  }
}

TEST_CASE("every project and shared corpus mesh: the decoder rebuilds the encoder's levels bit for bit") {
  std::vector<std::string> paths = {std::string(NMSH_CORPUS_DIR) + "/fandisk.obj",
                                    std::string(NMSH_CORPUS_DIR) + "/spot.obj",
                                    std::string(NMSH_CORPUS_DIR) + "/fertility.off"};
  // Larger real meshes from the shared corpus (a missing one fails the test).
  for (const char* name : {"rocker-arm.obj", "camelhead.off", "bunny70k.ply"}) {
    const std::string p = std::string(NMSH_SHARED_CORPUS_DIR) + "/" + name;
    if (FILE* f = std::fopen(p.c_str(), "rb")) {
      std::fclose(f);
      paths.push_back(p);
    } else {
      FAIL_CHECK("shared corpus mesh missing: " << p << " (no silent skips: ../shared/corpus must be present)");
    }
  }
  for (const std::string& path : paths) {
    CAPTURE(path);
    PreparedInput in;
    std::string err;
    REQUIRE(prepare_input(path, PrepareOptions{}, &in, &err));
    EncodeOptions opt;
    opt.quality = 55;
    opt.fixed_quality = true;  // one encode per mesh: this is about bit-exactness, not rate
    EncodeResult res;
    REQUIRE(encode_mesh(in, opt, &res, &err));
    NmshStreamDecoder dec;
    NmshResult r = dec.append(res.bytes.data(), res.bytes.size());
    int levels_seen = 0;
    for (; r.status != NmshStatus::Finished; r = dec.append(nullptr, 0)) {
      REQUIRE(r.status != NmshStatus::Error);
      REQUIRE(r.status != NmshStatus::NeedMoreData);
      if (r.status != NmshStatus::LevelReady) continue;
      const Mesh& want = res.remesh.levels[r.level];
      CHECK(dec.triangles() == want.triangles);
      CHECK(dec.positions() == want.positions);
      ++levels_seen;
    }
    CHECK(levels_seen == static_cast<int>(res.remesh.levels.size()));
  }
}

TEST_CASE("a cube that cannot be simplified keeps its quality under VNM (folded parameter images skipped)") {
  // The base is the input itself, so quantizing the base perturbs every vertex; the
  // variational solve used to pull two corners 5 % of the edge off the surface.
  const std::string path = "encode_cube.ply";
  std::string err;
  REQUIRE(write_mesh(path, cube(1.0, 1), err));
  PreparedInput in;
  REQUIRE(prepare_input(path, PrepareOptions{}, &in, &err));
  double psnr[2];
  for (int i = 0; i < 2; ++i) {
    EncodeOptions opt;
    opt.quality = 60;
    opt.fixed_quality = true;  // the same step for both methods
    opt.level_errors = true;
    if (i == 1) opt.remesh.method = RemeshMethod::INM;
    EncodeResult r;
    REQUIRE(encode_mesh(in, opt, &r, &err));
    psnr[i] = r.psnr;
  }
  CHECK(psnr[1] > 70);              // INM: quantization noise only
  CHECK(psnr[0] > psnr[1] - 3.0);   // VNM no worse than a few dB below it
}
