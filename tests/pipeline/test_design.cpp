// design() end to end on a small example: the vertex bound holds by
// construction (the developability loop is tethered to the target), with
// and without the warm start of the developability loop.
#include <gtest/gtest.h>

#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/pipeline/design.hpp"

using namespace velum;

namespace {

// Largest vertex distance between the final membrane and its target, as a
// fraction of the bbox diagonal.
double max_vertex_deviation(const DesignResult& r) {
  return (r.membrane.V - r.target.V).rowwise().norm().maxCoeff() / r.bbox_diagonal;
}

}  // namespace

TEST(Design, EveryVertexStaysWithinTheBoundWarmOrCold) {
  for (const char* name : {"wave"}) {
    const TriMesh input = make_example(name, 0);
    for (bool warm : {true, false}) {
      DesignParams p;
      p.warm_develop = warm;
      p.threads = 1;
      const DesignResult r = design(input, p);
      ASSERT_TRUE(r.valid) << name << " warm " << warm << ": " << r.reason;
      ASSERT_EQ(r.membrane.num_vertices(), r.target.num_vertices());
      // The vertex bound is 0.97 of the final delta (the rest is room for
      // the distance between vertices); the delta never exceeds delta_max.
      EXPECT_LE(max_vertex_deviation(r), 0.97 * r.summary.delta_pct / 100.0 * (1 + 1e-9)) << name << " " << warm;
      EXPECT_LE(r.summary.delta_pct, 100.0 * p.delta_max * (1 + 1e-9));
      EXPECT_LE(r.summary.max_error_pct, 100.0 * p.delta_max * (1 + 1e-9));
      EXPECT_GT(r.summary.anchors, 0);
      // Every patch within the stretch limits.
      EXPECT_LE(r.summary.max_distortion_pct, 100.0 * p.max_max_stretch * (1 + 1e-9)) << name << " " << warm;
    }
  }
}
