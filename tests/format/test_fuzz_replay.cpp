// Replays the fuzz corpus (tests/fuzz/corpus: seeds and every input that once
// crashed) and the invalid golden files through the fuzz harness, as an ordinary
// test in every build (gcc, ASan, CI), so fixed fuzz findings stay fixed.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "tests/fuzz/fuzz_harness.h"
#include "tests/fuzz/fuzz_read_harness.h"

namespace fs = std::filesystem;

namespace {
std::vector<uint8_t> read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
}  // namespace

TEST_CASE("fuzzCorpusReplaysWithoutCrashOrBrokenInvariant") {
  const fs::path dir = fs::path(NMSH_CORPUS_DIR) / ".." / "tests" / "fuzz" / "corpus";
  REQUIRE(fs::is_directory(dir));
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::vector<uint8_t> b = read_file(entry.path());
    nmsh::fuzz::fuzz_one(b.data(), b.size());  // aborts on a broken invariant
    ++n;
  }
  MESSAGE(n << " corpus inputs replayed");
  CHECK(n >= 20);
}

TEST_CASE("invalidGoldenFilesReplayInBothModes") {
  const fs::path dir = fs::path(NMSH_CORPUS_DIR) / "golden" / "invalid";
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".nmsh") continue;
    std::vector<uint8_t> b = read_file(entry.path());
    for (uint8_t mode : {uint8_t(0), uint8_t(1)}) {
      std::vector<uint8_t> in = b;
      in.push_back(mode);
      nmsh::fuzz::fuzz_one(in.data(), in.size());
    }
    ++n;
  }
  CHECK(n >= 10);
}

TEST_CASE("readerFuzzCorporaReplayWithoutCrashOrBrokenInvariant") {
  // tests/fuzz/corpus/<format>/: the seeds of fuzz_read_<format> and every input that
  // once crashed a reader (tests/fuzz/fuzz_read_harness.h checks each).
  const fs::path root = fs::path(NMSH_CORPUS_DIR) / ".." / "tests" / "fuzz" / "corpus";
  const std::pair<const char*, nmsh::MeshFormat> formats[] = {{"ply", nmsh::MeshFormat::Ply},
                                                              {"obj", nmsh::MeshFormat::Obj},
                                                              {"off", nmsh::MeshFormat::Off},
                                                              {"stl", nmsh::MeshFormat::Stl}};
  for (const auto& [dir, fmt] : formats) {
    const std::string name = dir;
    CAPTURE(name);
    REQUIRE(fs::is_directory(root / dir));
    int n = 0;
    for (const auto& entry : fs::directory_iterator(root / dir)) {
      const std::vector<uint8_t> b = read_file(entry.path());
      nmsh::fuzz::fuzz_read(fmt, b.data(), b.size());  // aborts on a broken invariant
      ++n;
    }
    CHECK(n >= 2);
  }
}
