// design_on_layout (pipeline/design.hpp), the editor's anchor edits: the
// design before comes back as it was for the same parameters; a pinned
// anchor keeps every patch, face by face, and holds within delta; an edit
// that changes the surface (an added seam) designs anew, and says why.
#include <gtest/gtest.h>

#include <set>

#include "velum/examples/shapes.hpp"
#include "velum/pipeline/design.hpp"

using namespace velum;

namespace {

const TriMesh& wave() {
  static const TriMesh m = make_example("wave", 16);
  return m;
}

const DesignResult& first_design() {
  static const DesignResult r = design(wave(), DesignParams{});
  return r;
}

std::set<int> anchor_vertices(const DesignResult& r) {
  std::set<int> v;
  for (const Anchor& a : r.anchors) v.insert(a.vertex);
  return v;
}

}  // namespace

TEST(DesignOnLayout, TheSameParametersGiveTheDesignBack) {
  const DesignResult& a = first_design();
  ASSERT_TRUE(a.valid) << a.reason;
  ASSERT_GT(a.summary.patches, 1);
  const DesignResult b = design_on_layout(wave(), DesignParams{}, a);
  EXPECT_EQ(b.layout_note, "the layout of the design before, its anchors and patterns solved again");
  EXPECT_TRUE(b.valid) << b.reason;
  EXPECT_EQ(b.layout.face_patch, a.layout.face_patch);
  EXPECT_EQ(b.summary.delta_pct, a.summary.delta_pct);
  EXPECT_EQ(b.surface, a.surface) << "the prepared surface is reused";
  EXPECT_EQ(b.timings.working_mesh, 0.0);
  EXPECT_LE(b.summary.max_error_pct, 100 * DesignParams{}.delta_max);
}

TEST(DesignOnLayout, APinnedAnchorKeepsThePatches) {
  const DesignResult& a = first_design();
  // The interior vertex nearest the centroid.
  const Topology topo = build_topology(a.target);
  const Vec3 c = a.target.V.colwise().mean().transpose();
  int v = -1;
  for (int u = 0; u < a.target.num_vertices(); ++u)
    if (!topo.boundary_vertex[u] && (v < 0 || (a.target.vertex(u) - c).norm() < (a.target.vertex(v) - c).norm())) v = u;
  DesignParams p;
  p.pinned_anchors.push_back(a.target.vertex(v));
  const DesignResult b = design_on_layout(wave(), p, a);
  ASSERT_TRUE(b.valid) << b.reason << " / " << b.layout_note;
  EXPECT_EQ(b.layout_note.rfind("the layout of the design before", 0), 0u) << b.layout_note;
  EXPECT_EQ(b.layout.face_patch, a.layout.face_patch);
  EXPECT_EQ(anchor_vertices(b).count(v), 1u);
  EXPECT_LE(b.summary.max_error_pct, 100 * p.delta_max * (1 + 1e-9));
  EXPECT_TRUE(b.summary.all_patches_valid);
}

TEST(DesignOnLayout, AnAddedSeamDesignsAnew) {
  const DesignResult& a = first_design();
  const TriMesh& t = a.target;
  const Eigen::RowVector3d lo = t.V.colwise().minCoeff(), hi = t.V.colwise().maxCoeff();
  DesignParams p;
  const Vec3 from(lo.x(), 0.5 * (lo.y() + hi.y()), 0), to(hi.x(), 0.5 * (lo.y() + hi.y()), 0);
  p.added_seams.push_back({from, to});
  const DesignResult b = design_on_layout(wave(), p, a);
  EXPECT_EQ(b.layout_note.rfind("designed anew: the layout before does not hold (the working mesh or its feature lines changed)", 0), 0u)
      << b.layout_note;
  EXPECT_NE(b.surface, a.surface);
}
