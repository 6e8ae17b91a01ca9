// design_on_layout (pipeline/design.hpp), the editor's anchor edits: the
// design before comes back as it was for the same parameters; a pinned
// anchor keeps every patch, face by face, and holds within delta; an edit
// added seam cuts the kept layout; a seam that cannot (along a kept path)
// designs anew, and says why.
#include <gtest/gtest.h>

#include <set>

#include "velum/examples/shapes.hpp"
#include "velum/pipeline/design.hpp"
#include "velum/pipeline/stages.hpp"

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

// An added seam cuts the kept layout: every seam edge of the design before
// is still one, the new seam's edges are seams too, the patches it does not
// cross keep their faces, the surface keeps its working mesh and field, and
// the design holds within delta.
TEST(DesignOnLayout, AnAddedSeamCutsTheKeptLayout) {
  const DesignResult& a = first_design();
  const TriMesh& t = a.target;
  const Eigen::RowVector3d lo = t.V.colwise().minCoeff(), hi = t.V.colwise().maxCoeff();
  DesignParams p;
  const double y = lo.y() + 0.3 * (hi.y() - lo.y());
  const Vec3 from(lo.x(), y, 0), to(hi.x(), y, 0);
  p.added_seams.push_back(AddedSeam{{from, to}});
  const DesignResult b = design_on_layout(wave(), p, a);
  ASSERT_EQ(b.layout_note, "the layout of the design before, cut by the added seams; its anchors and patterns solved again")
      << b.layout_note;
  ASSERT_TRUE(b.valid) << b.reason;
  EXPECT_LE(b.summary.max_error_pct, 100 * p.delta_max * (1 + 1e-9));
  EXPECT_GT(b.summary.patches, a.summary.patches);
  EXPECT_EQ(b.feature_paths, a.feature_paths + 1);
  ASSERT_NE(b.surface, a.surface);
  EXPECT_EQ(b.surface->work.V, a.surface->work.V) << "the working mesh is kept";
  EXPECT_EQ(b.timings.field, 0.0) << "and its field";
  ASSERT_EQ(b.layout.seam_edge.size(), a.layout.seam_edge.size());
  for (size_t e = 0; e < a.layout.seam_edge.size(); ++e)
    if (a.layout.seam_edge[e]) {
      EXPECT_TRUE(b.layout.seam_edge[e]) << "seam edge " << e << " of the design before";
    }
  const Topology topo = build_topology(t);
  std::set<int> crossed;  // patches of a that the new seam runs through
  for (int e : b.surface->added_seams.at(0).edges) {
    EXPECT_TRUE(b.layout.seam_edge[e]);
    for (int f : {topo.edge_faces(e, 0), topo.edge_faces(e, 1)})
      if (f >= 0) crossed.insert(a.layout.face_patch[f]);
  }
  // A patch of a the seam does not cross is one patch of b, face for face.
  for (int q = 0; q < a.summary.patches; ++q) {
    if (crossed.count(q)) continue;
    std::set<int> image;
    for (int f = 0; f < t.num_faces(); ++f)
      if (a.layout.face_patch[f] == q) image.insert(b.layout.face_patch[f]);
    EXPECT_EQ(image.size(), 1u) << "patch " << q;
  }
}

// A seam along a path of the design before cannot cut it: designed anew, saying why.
TEST(DesignOnLayout, ASeamAlongAKeptPathDesignsAnew) {
  const DesignResult& a = first_design();
  ASSERT_GT(a.paths.size(), static_cast<size_t>(a.feature_paths));
  const TracedPath& path = a.paths[a.feature_paths];
  DesignParams p;
  p.added_seams.push_back(AddedSeam{{a.target.vertex(path.vertices.front()),
                                     a.target.vertex(path.vertices[path.vertices.size() / 2]),
                                     a.target.vertex(path.vertices.back())}});
  const DesignResult b = design_on_layout(wave(), p, a);
  EXPECT_EQ(b.layout_note.rfind("designed anew: the layout before does not hold (its paths do not fit", 0), 0u)
      << b.layout_note;
}

// A seam the design chose, taken out by one of its vertices: the patches
// beside it merge on the kept layout, its edges are seams no more and the
// other paths' are; a whole design of the same parameters lays no seam
// through that vertex either.
TEST(DesignOnLayout, ARemovedSeamMergesThePatchesBesideIt) {
  const DesignResult& a = first_design();
  ASSERT_GT(a.paths.size(), static_cast<size_t>(a.feature_paths));
  const TracedPath& path = a.paths.back();
  const int v = path.vertices[path.vertices.size() / 2];
  DesignParams p;
  p.removed_seams.push_back(a.target.vertex(v));
  const DesignResult b = design_on_layout(wave(), p, a);
  ASSERT_EQ(b.layout_note.rfind("the layout of the design before, less ", 0), 0u) << b.layout_note << " / paths " << a.paths.size() << " features " << a.feature_paths;
  EXPECT_TRUE(b.valid) << b.reason;
  EXPECT_LT(b.summary.patches, a.summary.patches);
  EXPECT_LT(b.paths.size(), a.paths.size());
  for (const int e : path.edges) EXPECT_FALSE(b.layout.seam_edge[e]) << "edge " << e << " of the removed seam";
  for (const TracedPath& q : b.paths) {
    EXPECT_EQ(std::count(q.vertices.begin(), q.vertices.end(), v), 0);
    for (const int e : q.edges) EXPECT_TRUE(a.layout.seam_edge[e]) << "a kept seam";
  }
  const DesignResult c = design(wave(), p);
  for (const TracedPath& q : c.paths) EXPECT_EQ(std::count(q.vertices.begin(), q.vertices.end(), v), 0);
}
