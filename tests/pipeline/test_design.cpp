// design() end to end on a small example: the vertex bound holds by
// construction (the developability loop is tethered to the target), with
// and without the warm start of the developability loop.
#include <gtest/gtest.h>

#include "velum/core/geometry.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/mesh/surface.hpp"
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

// The promise is delta of the input, not of the working mesh. hypar_quad's
// quads, split into triangles, make a working mesh 0.48% of the diagonal off
// the input (its design took 0.97 of delta against its target, and its two-
// sided error reached 1.57% at a final delta of 1.61%): the design spends
// only delta less that distance against its target.
TEST(Design, AWorkingMeshOffTheInputLeavesItsDistanceOutOfDelta) {
  const TriMesh input = load_surface(std::string(VELUM_DATA_DIR) + "/hypar_quad.obj").mesh;
  DesignParams p;
  p.threads = 1;
  const DesignResult r = design(input, p);
  ASSERT_TRUE(r.valid) << r.reason;
  const double offset = r.summary.working_mesh_distance_pct / 100.0, delta = r.summary.delta_pct / 100.0;
  ASSERT_GT(offset, 0.2 * p.delta_max) << "the working mesh is on the input: nothing to check";
  EXPECT_LE(max_vertex_deviation(r), 0.97 * (delta - offset) * (1 + 1e-9));
  // Hence (a face of the membrane is within the vertex bound of the same
  // face of its target, which is within offset of the input, give or take
  // the paths' smoothing) the two-sided error stays below delta.
  EXPECT_LE(r.summary.max_error_pct, 100.0 * delta * (1 + 1e-9));
}

// The anchor descent on the final layout (DesignParams::anchor_descent):
// kept only when every patch stays solved with fewer anchors, so a design
// never has more anchors with it, and stays within the bound. On the wave
// (37 anchors without it at the time of writing) it leaves out a third.
TEST(Design, AnchorDescentNeverAddsAnchorsAndKeepsTheBound) {
  const TriMesh input = make_example("wave", 0);
  DesignParams p;
  p.threads = 1;
  const DesignResult with = design(input, p);
  p.anchor_descent = false;
  const DesignResult without = design(input, p);
  ASSERT_TRUE(with.valid) << with.reason;
  ASSERT_TRUE(without.valid) << without.reason;
  EXPECT_LE(with.summary.anchors, without.summary.anchors);
  EXPECT_LT(with.summary.anchors, 0.9 * without.summary.anchors);
  EXPECT_LE(max_vertex_deviation(with), 0.97 * with.summary.delta_pct / 100.0 * (1 + 1e-9));
  EXPECT_LE(with.summary.max_distortion_pct, 100.0 * p.max_max_stretch * (1 + 1e-9));
  EXPECT_LT(with.summary.equilibrium_residual, 1e-8);
  // The history says so: one "anchors" step, accepted.
  int steps = 0, accepted = 0;
  for (const DesignStep& s : with.history)
    if (s.stage == "anchors") ++steps, accepted += s.accepted;
  EXPECT_EQ(steps, 1);
  EXPECT_EQ(accepted, 1);
  for (const DesignStep& s : without.history) EXPECT_NE(s.stage, "anchors");
}

// With two threads the simplification and the finalization evaluate a trial
// and the one after it at once (the second is kept when the first is
// rejected). The trials, their verdicts and the design are those of one
// thread, bit for bit. On the dome both stages have a rejected trial with
// another after it, so the second evaluation is used, not only started.
// (The cone has them too, but removing two paths instead of the next one
// alone makes its layout invalid and leaves its history as it was; it also
// took 90 s of the sanitizer build's time.)
TEST(Design, TrialsTwoAtATimeGiveTheSameDesignAsOneAtATime) {
  int used[2] = {0, 0};  // simplify, finalize: a rejected trial with another after it
  const TriMesh input = make_example("dome", 0);
  DesignParams p;
  p.threads = 1;
  const DesignResult one = design(input, p);
  p.threads = 2;
  const DesignResult two = design(input, p);
  ASSERT_TRUE(one.valid) << one.reason;
  ASSERT_TRUE(two.valid) << two.reason;

  ASSERT_EQ(one.history.size(), two.history.size());
  for (size_t i = 0; i < one.history.size(); ++i) {
    const DesignStep &a = one.history[i], &b = two.history[i];
    EXPECT_EQ(a.stage, b.stage) << "step " << i;
    EXPECT_EQ(a.accepted, b.accepted) << "step " << i;
    EXPECT_EQ(a.paths, b.paths) << "step " << i;
    EXPECT_EQ(a.patches, b.patches) << "step " << i;
    EXPECT_EQ(a.solved, b.solved) << "step " << i;
    EXPECT_EQ(a.anchors, b.anchors) << "step " << i;
    EXPECT_EQ(a.delta, b.delta) << "step " << i;
    if (i + 1 < one.history.size() && !a.accepted && one.history[i + 1].stage == a.stage) {
      used[0] += a.stage == "simplify";
      used[1] += a.stage == "finalize";
    }
  }
  EXPECT_EQ(one.summary.patches, two.summary.patches);
  EXPECT_EQ(one.summary.anchors, two.summary.anchors);
  EXPECT_EQ(one.summary.delta_pct, two.summary.delta_pct);
  ASSERT_EQ(one.membrane.V.rows(), two.membrane.V.rows());
  EXPECT_EQ((one.membrane.V - two.membrane.V).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(one.anchors.size(), two.anchors.size());
  for (size_t i = 0; i < one.anchors.size(); ++i) EXPECT_EQ(one.anchors[i].vertex, two.anchors[i].vertex);
  EXPECT_GT(used[0], 0);
  EXPECT_GT(used[1], 0);
}
