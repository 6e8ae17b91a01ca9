// design_on_layout (pipeline/design.hpp), the editor's anchor edits: the
// design before comes back as it was for the same parameters; a pinned
// anchor keeps every patch, face by face, and holds within delta; an edit
// added seam cuts the kept layout; a seam that cannot (along a kept path)
// designs anew, and says why; a removed seam merges the patches beside it
// without leaving its anchors inside, or designs anew when they were needed.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "velum/examples/shapes.hpp"
#include "velum/mesh/surface.hpp"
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

namespace {

// Every anchor the solver selected stands on a side of the layout (a seam or
// the boundary), or is a mast.
bool anchors_on_sides(const DesignResult& r) {
  const std::vector<char> on_side = side_vertices(build_topology(r.target), r.layout);
  return std::all_of(r.anchors.begin(), r.anchors.end(),
                     [&](const Anchor& a) { return a.kind != AnchorKind::Free || on_side[a.vertex]; });
}

// How many anchors the solver selected stand inside the surface on path.
int interior_anchors_on(const DesignResult& r, const Topology& topo, const TracedPath& path) {
  int n = 0;
  for (const Anchor& a : r.anchors)
    n += a.kind == AnchorKind::Free && !topo.boundary_vertex[a.vertex] &&
         std::count(path.vertices.begin(), path.vertices.end(), a.vertex) > 0;
  return n;
}

}  // namespace

// The wave's seams all carry anchors inside the surface, which the membrane
// needs: taking one out designs anew (the kept anchors and seams no longer
// hold within delta), and either way no seam passes the removed point and
// no selected anchor stands inside a patch.
TEST(DesignOnLayout, ARemovedSeamThatCarriedAnchorsIsDesignedAnew) {
  const DesignResult& a = first_design();
  ASSERT_GT(a.paths.size(), static_cast<size_t>(a.feature_paths));
  ASSERT_TRUE(anchors_on_sides(a));
  const Topology topo = build_topology(a.target);
  for (size_t i = a.feature_paths; i < a.paths.size(); ++i) {
    const TracedPath& path = a.paths[i];
    ASSERT_GT(interior_anchors_on(a, topo, path), 0) << "path " << i;
    const int v = path.vertices[path.vertices.size() / 2];
    DesignParams p;
    p.removed_seams.push_back(a.target.vertex(v));
    const DesignResult b = design_on_layout(wave(), p, a);
    SCOPED_TRACE("path " + std::to_string(i) + ": " + b.layout_note);
    EXPECT_EQ(b.layout_note.rfind("designed anew: the layout before does not hold", 0), 0u);
    EXPECT_TRUE(b.valid || !b.reason.empty());
    EXPECT_TRUE(anchors_on_sides(b));
    for (const TracedPath& q : b.paths) EXPECT_EQ(std::count(q.vertices.begin(), q.vertices.end(), v), 0);
  }
}

namespace {

// The vertex of path i nearest its middle whose one-ring meets no other path
// of r (so taking it out takes out that seam alone); -1 when there is none.
int lone_vertex(const DesignResult& r, const Topology& topo, size_t i) {
  std::vector<char> other(r.target.num_vertices(), 0);
  for (size_t j = 0; j < r.paths.size(); ++j)
    if (j != i)
      for (const int u : r.paths[j].vertices) other[u] = 1;
  const std::vector<int>& pv = r.paths[i].vertices;
  int best = -1;
  for (size_t k = 0; k < pv.size(); ++k) {
    const int v = pv[k];
    bool lone = !topo.boundary_vertex[v] && !other[v];
    for (const int u : topo.neighbors(v)) lone = lone && !other[u];
    const auto off = [&](size_t q) { return std::abs(static_cast<double>(q) - 0.5 * (pv.size() - 1)); };
    if (lone && (best < 0 || off(k) < off(static_cast<size_t>(best)))) best = static_cast<int>(k);
  }
  return best < 0 ? -1 : pv[best];
}

}  // namespace

// A real roof (british_museum_roof, two mirror planes): its seams, one orbit
// at a time (the fewest interior anchors first), are taken out at a vertex no
// other seam comes near until one keeps the layout. That one merges the
// patches beside it, keeps no anchor inside the merged patch and holds within
// delta; the whole design of the same parameters lays no seam there either.
TEST(DesignOnLayout, ARemovedSeamMergesThePatchesBesideItOnARealRoof) {
  const TriMesh m = load_surface(std::string(VELUM_DATA_DIR) + "/british_museum_roof.ply").mesh;
  const DesignResult a = design(m, DesignParams{});
  ASSERT_TRUE(a.valid) << a.reason;
  ASSERT_TRUE(anchors_on_sides(a));
  const Topology topo = build_topology(a.target);
  std::vector<std::pair<int, size_t>> order;
  for (size_t i = a.feature_paths; i < a.paths.size(); ++i)
    order.emplace_back(interior_anchors_on(a, topo, a.paths[i]), i);
  std::sort(order.begin(), order.end());
  std::vector<char> tried(a.paths.size(), 0);
  std::string tries;
  for (const auto& [anchors, i] : order) {
    const int v = tried[i] ? -1 : lone_vertex(a, topo, i);
    if (v < 0) continue;
    DesignParams p;
    p.removed_seams.push_back(a.target.vertex(v));
    std::vector<char> blocked(a.target.num_vertices(), 0);
    for (const int u : removed_seam_vertices(*a.surface, p)) blocked[u] = 1;
    for (size_t j = 0; j < a.paths.size(); ++j)  // its mirror images go with it
      for (const int u : a.paths[j].vertices) tried[j] = tried[j] || blocked[u];
    const DesignResult b = design_on_layout(m, p, a);
    tries += "\n  seam " + std::to_string(i) + " (" + std::to_string(anchors) + " interior anchors): " + b.layout_note;
    for (const TracedPath& q : b.paths) EXPECT_EQ(std::count(q.vertices.begin(), q.vertices.end(), v), 0) << tries;
    EXPECT_TRUE(anchors_on_sides(b)) << tries;
    if (b.layout_note.rfind("the layout of the design before, less ", 0) != 0) continue;
    EXPECT_TRUE(b.valid) << b.reason;
    EXPECT_LT(b.summary.patches, a.summary.patches);
    EXPECT_LT(b.paths.size(), a.paths.size());
    EXPECT_LE(b.summary.max_error_pct, 100 * DesignParams{}.delta_max);
    for (const int e : a.paths[i].edges) EXPECT_FALSE(b.layout.seam_edge[e]) << "edge " << e << " of the removed seam";
    for (const TracedPath& q : b.paths)
      for (const int e : q.edges) EXPECT_TRUE(a.layout.seam_edge[e]) << "a kept seam";
    const DesignResult c = design(m, p);
    for (const TracedPath& q : c.paths) EXPECT_EQ(std::count(q.vertices.begin(), q.vertices.end(), v), 0);
    return;
  }
  FAIL() << "no seam of " << order.size() << " could be taken out of the kept layout:" << tries;
}
