// Native decode timing of .nmsh files, to compare decoder builds within one run (run by
// hand; not a test). Best of REPS decode_nmsh calls per file, and the FNV-1a hash of the
// final level (positions then triangles, as corpus/golden/hashes.txt) so that two builds
// can be checked bit-identical on real streams. Memory is kept by malloc between
// decodes (as WASM memory is), so the kernel's page faults do not dominate. Also the best
// thread CPU time, which other processes on a loaded machine disturb less than wall time.
//   g++ -std=c++20 -O3 -ffp-contract=off -I. format/*.cpp web/bench/native-decode.cpp -o /tmp/native-decode
//   /tmp/native-decode 15 build/web-bench/horse.nmsh build/web-bench/igea.nmsh
// NMSH_THREADS=2 decodes with NmshStreamDecoder::set_threads(2) (add -pthread to the build);
// the CPU time is then the calling thread's only.
#include <malloc.h>
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include "format/nmsh_decoder.h"

using namespace nmsh;

static double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static uint64_t fnv1a64(const void* p, size_t n, uint64_t h) {
  const uint8_t* b = static_cast<const uint8_t*>(p);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: native-decode REPS FILE.nmsh...\n");
    return 1;
  }
  const int reps = std::atoi(argv[1]);
  const int threads = std::getenv("NMSH_THREADS") ? std::atoi(std::getenv("NMSH_THREADS")) : 1;
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  for (int a = 2; a < argc; ++a) {
    std::ifstream f(argv[a], std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(f)), {});
    double best = 1e300, best_cpu = 1e300;
    size_t triangles = 0;
    uint64_t hash = 14695981039346656037ull;
    for (int r = 0; r < reps; ++r) {
      Mesh m;
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_ms();
      NmshError e = NmshError::None;
      {
        NmshStreamDecoder dec;
        dec.set_threads(threads);
        NmshResult res = dec.append(bytes.data(), bytes.size());
        while (res.status == NmshStatus::HeaderReady || res.status == NmshStatus::LevelReady) res = dec.append(nullptr, 0);
        if (res.status == NmshStatus::NeedMoreData) res = dec.finish();
        if (res.status == NmshStatus::Error) e = res.error;
        else dec.take_mesh(&m);
      }
      const double cpu = cpu_ms() - c0;
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (e != NmshError::None) {
        std::fprintf(stderr, "native-decode: error: %s: %s\n", argv[a], nmsh_error_message(e));
        return 1;
      }
      if (ms < best) best = ms;
      if (cpu < best_cpu) best_cpu = cpu;
      if (r == 0) {
        triangles = m.triangles.size();
        hash = fnv1a64(m.positions.data(), m.positions.size() * sizeof(Vec3), hash);
        hash = fnv1a64(m.triangles.data(), m.triangles.size() * sizeof(Tri), hash);
      }
    }
    std::printf("%s: %zu triangles, best %.2f ms (CPU %.2f ms), %.1f M triangles/s, final level %016llx\n", argv[a], triangles,
                best, best_cpu, triangles / best / 1e3, static_cast<unsigned long long>(hash));
  }
}
