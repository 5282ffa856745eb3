// The foot rule of the pierce (RemeshOptions::foot_reach) on a real mesh: it only adds
// acceptable hits (level 1, where both runs see the same mesh, has no more non-normal
// vertices), it lowers the count of the finest level's pierce points that fall back (to a
// non-normal vertex, or at a VNM level to a start on the normal line), and it leaves the
// error where it was.
#include <doctest/doctest.h>

#include "codec/encode/pipeline.h"
#include "codec/remesh/remesher.h"

using namespace nmsh;

TEST_CASE("foot rule: a superset of hits at level 1, fewer fallbacks, same error (spot, VNM)") {
  PreparedInput in;
  std::string err;
  REQUIRE(prepare_input(std::string(NMSH_CORPUS_DIR) + "/spot.obj", PrepareOptions{}, &in, &err));
  RemeshResult res[2];
  for (int k = 0; k < 2; ++k) {
    RemeshOptions opt;
    opt.method = RemeshMethod::VNM;
    opt.levels = 3;
    opt.foot_reach = k ? 1.5 : 0.0;
    opt.min_param_area = 0;  // the foot rule alone: untangle_level would revert some of its hits
    REQUIRE(remesh(*in.param, *in.bvh, opt, &res[k], &err));
  }
  CHECK(res[1].stats[0].non_normal <= res[0].stats[0].non_normal);
  auto fallbacks = [](const RemeshLevelStats& st) { return st.non_normal + st.on_line; };
  const size_t without = fallbacks(res[0].stats.back()), with = fallbacks(res[1].stats.back());
  CAPTURE(without);
  CAPTURE(with);
  CHECK(with < without);
  // Same error to a few percent: RMS of the finest level's vertices to the input.
  double e[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    for (const Vec3& p : res[k].levels.back().positions) e[k] += in.bvh->closest_point(p).dist2;
    e[k] /= double(res[k].levels.back().positions.size());
  }
  CHECK(e[1] < 1.1 * e[0]);
}
