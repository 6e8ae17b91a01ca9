// The designer's edits (pipeline/edits.hpp): the edit list's semantics
// (order, taking an edit back, errors that change nothing) and what the edits
// do to the prepared surface: pinned anchors are required, removed ones
// excluded (with their mirror images), added seams run boundary to boundary
// through the given points.
#include <gtest/gtest.h>

#include <algorithm>

#include "velum/core/errors.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/pipeline/edits.hpp"
#include "velum/pipeline/stages.hpp"

using namespace velum;

namespace {

nlohmann::json edit_list(const std::string& edits) {
  return nlohmann::json::parse(R"({"schema": 1, "edits": )" + edits + "}");
}

bool contains(const std::vector<int>& sorted, int v) { return std::binary_search(sorted.begin(), sorted.end(), v); }

}  // namespace

TEST(Edits, AppliedInOrderAndTakenBack) {
  DesignParams p;
  apply_edits(edit_list(R"([{"op": "pin_anchor", "position": [1, 2, 3]},
                            {"op": "remove_anchor", "position": [4, 5, 6]},
                            {"op": "pin_anchor", "position": [4, 5, 6]},
                            {"op": "set", "delta": 0.035, "edges": "free", "cable_tension": 2.5},
                            {"op": "add_seam", "points": [[0, 0, 0], [1, 0, 0]]},
                            {"op": "add_seam", "points": [[0, 1, 0], [1, 1, 0]]},
                            {"op": "remove_seam", "points": [[0, 0, 0], [1, 0, 0]]}])"),
              p, "e.json");
  ASSERT_EQ(p.pinned_anchors.size(), 1u);  // the pin of (4, 5, 6) took its removal back
  EXPECT_EQ(p.pinned_anchors[0], Vec3(1, 2, 3));
  EXPECT_TRUE(p.removed_anchors.empty());
  EXPECT_EQ(p.delta_max, 0.035);
  EXPECT_EQ(p.edges, EdgeModel::Free);
  EXPECT_EQ(p.cable_tension, 2.5);
  ASSERT_EQ(p.added_seams.size(), 1u);
  EXPECT_EQ(p.added_seams[0].points[0], Vec3(0, 1, 0));
  EXPECT_FALSE(p.added_seams[0].along_field);
}

// A move removes the anchor at "from" (or takes its pin back) and pins "to".
TEST(Edits, MoveAnchor) {
  DesignParams p;
  apply_edits(edit_list(R"([{"op": "move_anchor", "from": [1, 0, 0], "to": [2, 0, 0]},
                            {"op": "move_anchor", "from": [2, 0, 0], "to": [3, 0, 0]}])"),
              p, "e.json");
  ASSERT_EQ(p.pinned_anchors.size(), 1u);
  EXPECT_EQ(p.pinned_anchors[0], Vec3(3, 0, 0));
  ASSERT_EQ(p.removed_anchors.size(), 1u);
  EXPECT_EQ(p.removed_anchors[0], Vec3(1, 0, 0));
}

// Anchor edits and added seams keep the layout of the edits before them; the parameters of
// that layout's design are the list up to the last other edit.
TEST(Edits, TrailingAnchorEditsKeepTheLayoutOfTheEditsBefore) {
  EXPECT_TRUE(keeps_layout(nlohmann::json::parse(R"({"op": "pin_anchor", "position": [1, 2, 3]})")));
  EXPECT_TRUE(keeps_layout(nlohmann::json::parse(R"({"op": "move_anchor", "from": [1, 2, 3], "to": [1, 2, 4]})")));
  EXPECT_TRUE(keeps_layout(nlohmann::json::parse(R"({"op": "set", "cable_tension": 2})")));
  EXPECT_FALSE(keeps_layout(nlohmann::json::parse(R"({"op": "set", "cable_tension": 2, "delta": 0.03})")));
  EXPECT_TRUE(keeps_layout(nlohmann::json::parse(R"({"op": "add_seam", "points": [[0, 0, 0], [1, 0, 0]]})")));
  EXPECT_FALSE(keeps_layout(nlohmann::json::parse(R"({"op": "remove_seam", "points": [[0, 0, 0], [1, 0, 0]]})")));
  EXPECT_TRUE(keeps_layout(nlohmann::json::parse(R"({"op": "remove_seam", "position": [1, 0, 0]})")));
  DesignParams removed;
  apply_edits(edit_list(R"([{"op": "remove_seam", "position": [1, 2, 3]}])"), removed, "e.json");
  ASSERT_EQ(removed.removed_seams.size(), 1u);
  EXPECT_EQ(removed.removed_seams[0], Vec3(1, 2, 3));
  EXPECT_TRUE(removed.added_seams.empty());
  DesignParams base;
  const auto lp = layout_params(edit_list(R"([{"op": "pin_anchor", "position": [1, 2, 3]},
                                              {"op": "set", "delta": 0.03},
                                              {"op": "remove_anchor", "position": [4, 5, 6]},
                                              {"op": "set", "cable_tension": 2}])"),
                                base, "e.json");
  ASSERT_TRUE(lp.has_value());
  EXPECT_EQ(lp->delta_max, 0.03);
  ASSERT_EQ(lp->pinned_anchors.size(), 1u);
  EXPECT_TRUE(lp->removed_anchors.empty());
  EXPECT_EQ(lp->cable_tension, base.cable_tension);
  // Only anchor edits: the first design's layout.
  const auto first = layout_params(edit_list(R"([{"op": "pin_anchor", "position": [1, 2, 3]}])"), base, "e.json");
  ASSERT_TRUE(first.has_value());
  EXPECT_TRUE(first->pinned_anchors.empty());
  // Ending with a layout edit, or no edit: no layout to keep.
  EXPECT_FALSE(layout_params(edit_list(R"([{"op": "pin_anchor", "position": [1, 2, 3]}, {"op": "set", "edges": "free"}])"),
                             base, "e.json"));
  EXPECT_FALSE(layout_params(edit_list("[]"), base, "e.json"));
  EXPECT_THROW(layout_params(edit_list(R"([{"op": "fly"}])"), base, "e.json"), InvalidInputError);
}

TEST(Edits, ABadListNamesTheEditAndChangesNothing) {
  DesignParams p;
  const auto message = [&](const std::string& edits) -> std::string {
    try {
      apply_edits(edit_list(edits), p, "e.json");
    } catch (const InvalidInputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message(R"([{"op": "pin_anchor", "position": [1, 2, 3]}, {"op": "fly"}])"),
            "e.json: edit 2: unknown op 'fly' (expected pin_anchor, remove_anchor, move_anchor, add_seam, remove_seam or set)");
  EXPECT_TRUE(p.pinned_anchors.empty());  // the first edit was not kept
  EXPECT_NE(message(R"([{"op": "pin_anchor", "position": [1, "x", 3]}])").find("edit 1: a point must be 3 finite"),
            std::string::npos);
  EXPECT_NE(message(R"([{"op": "set", "delta": "big"}])").find("edit 1: cannot set \"delta\""), std::string::npos);
  EXPECT_NE(message(R"([{"op": "set", "colour": "red"}])").find("cannot set \"colour\""), std::string::npos);
  EXPECT_NE(message(R"([{"position": [0, 0, 0]}])").find("edit 1: needs \"op\""), std::string::npos);
  EXPECT_THROW(apply_edits(nlohmann::json::array(), p, "e.json"), InvalidInputError);
  EXPECT_EQ(p.delta_max, DesignParams{}.delta_max);
}

TEST(Edits, PinnedAndRemovedAnchorsWithTheirMirrorImages) {
  const TriMesh sail = make_example("sail4", 10);
  DesignParams p;
  const PreparedSurface plain = prepare_surface(sail, p);
  ASSERT_TRUE(plain.symmetry);
  // A point near the middle of the sail, and a boundary vertex of it.
  const Vec3 centre(0, 0, 2.6);
  int edge_vertex = -1;
  for (int v = 0; v < plain.work.num_vertices() && edge_vertex < 0; ++v)
    if (plain.topo.boundary_vertex[v] && plain.work.V(v, 0) < -0.1 && plain.work.V(v, 1) < -0.3) edge_vertex = v;
  ASSERT_GE(edge_vertex, 0);
  const Vec3 edge_point = plain.to_input(plain.work.V.row(edge_vertex)).row(0).transpose();
  p.pinned_anchors = {centre};
  p.removed_anchors = {edge_point};
  const PreparedSurface s = prepare_surface(sail, p);
  const BoundaryConditions bc = boundary_conditions(s, p);
  int centre_vertex = 0;
  (s.work.V.rowwise() - ((centre.transpose() - s.centre) / s.diag)).rowwise().squaredNorm().minCoeff(&centre_vertex);
  EXPECT_TRUE(contains(bc.required_anchors, centre_vertex));
  // The removed vertex and every image of it leave the candidates; the pinned one stays.
  for (const int v : s.symmetry->vertex_orbit(edge_vertex)) EXPECT_TRUE(contains(bc.excluded_anchors, v)) << v;
  EXPECT_EQ(bc.excluded_anchors.size(), s.symmetry->vertex_orbit(edge_vertex).size());
  const MembraneOptions mo = membrane_options(p, p.delta_max, bc, s.symmetry);
  EXPECT_EQ(mo.excluded_anchors, bc.excluded_anchors);
  // Removing a pinned point is a contradiction, refused with a reason.
  p.removed_anchors = {centre + Vec3(0, 0, 0.01)};
  EXPECT_THROW(boundary_conditions(prepare_surface(sail, p), p), InvalidInputError);
}

TEST(Edits, AnAddedSeamRunsFromBoundaryToBoundaryThroughItsPoints) {
  const TriMesh sail = make_example("sail4", 10);
  DesignParams p;
  p.symmetry.mode = SymmetryMode::None;
  p.added_seams = {AddedSeam{{Vec3(-0.24, -3.44, 2.7), Vec3(0, 0, 2.6), Vec3(0.24, 3.44, 2.7)}}};
  const PreparedSurface s = prepare_surface(sail, p);
  ASSERT_EQ(s.added_seams.size(), 1u);
  const FeatureLine& line = s.added_seams[0];
  EXPECT_TRUE(s.topo.boundary_vertex[line.vertices.front()] && s.topo.boundary_vertex[line.vertices.back()]);
  for (size_t i = 1; i + 1 < line.vertices.size(); ++i) EXPECT_FALSE(s.topo.boundary_vertex[line.vertices[i]]);
  ASSERT_EQ(line.edges.size() + 1, line.vertices.size());
  // It passes the middle point's nearest vertex.
  int mid = 0;
  (s.work.V.rowwise() - ((Vec3(0, 0, 2.6).transpose() - s.centre) / s.diag)).rowwise().squaredNorm().minCoeff(&mid);
  EXPECT_NE(std::find(line.vertices.begin(), line.vertices.end(), mid), line.vertices.end());
  // The path system starts with it.
  const auto ps = make_path_system(s, p);
  EXPECT_GE(ps->num_features(), 1);
  // One point is not a seam.
  p.added_seams = {AddedSeam{{Vec3(0, 0, 2.6)}}};
  EXPECT_THROW(prepare_surface(sail, p), InvalidInputError);
}

TEST(Edits, EveryAddedSeamIsKeptWhenTheSymmetryCannotKeepThemAll) {
  // One seam across the sail (its mirror images overlap it) and one across a corner: both stay,
  // and the symmetry gives way, with the reason.
  const TriMesh sail = make_example("sail4");  // at this resolution the long seam's images overlap it
  DesignParams p;
  p.added_seams = {AddedSeam{{Vec3(-2.0, -3.7, 3.6), Vec3(-2.6, -2.6, 3.57), Vec3(-3.7, -1.0, 3.1)}},
                   AddedSeam{{Vec3(-0.24, -3.44, 2.7), Vec3(0, 0, 2.6), Vec3(0.24, 3.44, 2.7)}}};
  const PreparedSurface s = prepare_surface(sail, p);
  std::vector<char> edges(s.topo.num_edges(), 0);
  for (const FeatureLine& l : s.added_seams)
    for (const int e : l.edges) edges[e] = 1;
  for (const AddedSeam& seam : p.added_seams) {
    const std::vector<Vec3>& points = seam.points;
    // The seam through each given point's nearest vertex is there.
    int mid = 0;
    (s.work.V.rowwise() - ((points[1].transpose() - s.centre) / s.diag)).rowwise().squaredNorm().minCoeff(&mid);
    bool found = false;
    for (const FeatureLine& l : s.added_seams)
      found = found || std::find(l.vertices.begin(), l.vertices.end(), mid) != l.vertices.end();
    EXPECT_TRUE(found) << points[1].transpose();
  }
  EXPECT_FALSE(s.symmetry);
  EXPECT_NE(s.symmetry_message.find("not used: an added seam"), std::string::npos) << s.symmetry_message;
  EXPECT_EQ(s.added_seams.size(), 2u);
}

namespace {

// Length-weighted mean misalignment of a chain of working-mesh edges with the
// cross field: (1 - cos 4 theta) / 2, 0 along a field direction, 1 at 45 degrees.
double misalignment(const PreparedSurface& s, const std::vector<int>& chain) {
  double sum = 0, length = 0;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    const int v = chain[i];
    Vec3 d = s.work.vertex(chain[i + 1]) - s.work.vertex(v);
    const Vec3 n = s.field.normal.row(v).transpose();
    d -= d.dot(n) * n;
    const double theta = std::atan2(d.dot(s.field.e2.row(v).transpose()), d.dot(s.field.e1.row(v).transpose())) - s.field.theta[v];
    sum += d.norm() * 0.5 * (1 - std::cos(4 * theta));
    length += d.norm();
  }
  return length > 0 ? sum / length : 0;
}

}  // namespace

// A seam along the field (add_seam "trace": "field") follows the principal
// directions: on the hypar (principal directions on the diagonals) a seam
// asked for straight across, side to side, is much better aligned with the
// field than the shortest path, and still runs from boundary to boundary
// through the points given.
TEST(Edits, ASeamAlongTheFieldFollowsThePrincipalDirections) {
  const TriMesh hypar = make_example("hypar", 16);
  const Topology t = build_topology(hypar);
  const Eigen::RowVector3d lo = hypar.V.colwise().minCoeff(), hi = hypar.V.colwise().maxCoeff(), mid = 0.5 * (lo + hi);
  auto nearest = [&](double x, double y, bool boundary) {
    int best = -1;
    for (int v = 0; v < hypar.num_vertices(); ++v)
      if (!boundary || t.boundary_vertex[v])
        if (best < 0 || std::hypot(hypar.V(v, 0) - x, hypar.V(v, 1) - y) <
                            std::hypot(hypar.V(best, 0) - x, hypar.V(best, 1) - y))
          best = v;
    return hypar.vertex(best);
  };
  const std::vector<Vec3> points = {nearest(lo.x(), mid.y(), true), nearest(mid.x(), mid.y(), false),
                                    nearest(hi.x(), mid.y(), true)};
  DesignParams p;
  p.symmetry.mode = SymmetryMode::None;
  double straight_m = 0, field_m = 0;
  for (const bool along_field : {false, true}) {
    p.added_seams = {AddedSeam{points, along_field}};
    const PreparedSurface s = prepare_surface(hypar, p);
    ASSERT_EQ(s.added_seams.size(), 1u);
    const FeatureLine& line = s.added_seams[0];
    EXPECT_TRUE(s.topo.boundary_vertex[line.vertices.front()] && s.topo.boundary_vertex[line.vertices.back()]);
    int centre = 0;
    (s.work.V.rowwise() - ((points[1].transpose() - s.centre) / s.diag)).rowwise().squaredNorm().minCoeff(&centre);
    EXPECT_NE(std::find(line.vertices.begin(), line.vertices.end(), centre), line.vertices.end());
    (along_field ? field_m : straight_m) = misalignment(s, line.vertices);
  }
  std::printf("[ seam     ] misalignment with the field: straight %.3f, along the field %.3f\n", straight_m, field_m);
  EXPECT_GT(straight_m, 0.5) << "straight across, the seam runs near 45 degrees to the principal directions";
  EXPECT_LT(field_m, 0.5 * straight_m);
  // The edit says which: "trace" is "straight" (the default) or "field".
  DesignParams q;
  apply_edits(edit_list(R"([{"op": "add_seam", "points": [[0, 0, 0], [1, 0, 0]], "trace": "field"},
                            {"op": "add_seam", "points": [[0, 1, 0], [1, 1, 0]]}])"),
              q, "e.json");
  ASSERT_EQ(q.added_seams.size(), 2u);
  EXPECT_TRUE(q.added_seams[0].along_field);
  EXPECT_FALSE(q.added_seams[1].along_field);
  EXPECT_THROW(apply_edits(edit_list(R"([{"op": "add_seam", "points": [[0, 0, 0], [1, 0, 0]], "trace": "bent"}])"), q, "e.json"),
               InvalidInputError);
}
