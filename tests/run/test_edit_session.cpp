// The editing session of `velum serve` (run/edit_session.hpp): an edit by
// vertex index becomes a position, pins and removes anchors in the preview
// design; undo gives the design before it back exactly and redo the one
// after; a bad edit changes nothing; the state the page draws is complete;
// saving runs the whole check with the edit list.
#include <gtest/gtest.h>

#include <set>

#include "velum/core/errors.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/pipeline/edits.hpp"
#include "velum/pipeline/stages.hpp"
#include "velum/run/edit_session.hpp"
#include "run/sail.hpp"

using namespace velum;

namespace {

using velum::test::sail;

CheckedDesignOptions sail_options() {
  CheckedDesignOptions o = velum::test::sail_options();
  o.params.symmetry.mode = SymmetryMode::None;  // one anchor per pin
  return o;
}

std::set<int> anchor_vertices(const EditSession& s) {
  std::set<int> v;
  for (const Anchor& a : s.current.result.anchors) v.insert(a.vertex);
  return v;
}

// The interior vertex of the working mesh nearest to its centroid.
int central_vertex(const EditSession& s) {
  const TriMesh& t = s.current.result.target;
  const Topology topo = build_topology(t);
  const Vec3 c = t.V.colwise().mean().transpose();
  int best = -1;
  for (int v = 0; v < t.num_vertices(); ++v)
    if (!topo.boundary_vertex[v] && (best < 0 || (t.vertex(v) - c).norm() < (t.vertex(best) - c).norm())) best = v;
  return best;
}

}  // namespace

TEST(EditSession, PinUndoRedoAndRemove) {
  EditSession s = open_edit_session(sail(), sail_options(), nullptr);
  ASSERT_TRUE(s.current.result.valid) << s.current.result.reason;
  EXPECT_EQ(s.revision, 0);
  const std::set<int> before = anchor_vertices(s);
  const Eigen::MatrixX3d membrane_before = s.current.result.membrane.V;
  const auto first_layout = s.current.result.layout.face_patch;
  const int v = central_vertex(s);
  ASSERT_GE(v, 0);
  ASSERT_EQ(before.count(v), 0u) << "the sail's centre is not an anchor of its own design";

  // Pinned by index: recorded as the vertex's position, and an anchor there.
  apply_edit(s, {{"op", "pin_anchor"}, {"vertex", v}});
  ASSERT_EQ(s.edits.size(), 1u);
  const Vec3 p = s.current.result.target.vertex(v);
  const auto& pos = s.edits[0]["position"];
  EXPECT_EQ(Vec3(pos[0].get<double>(), pos[1].get<double>(), pos[2].get<double>()), p);
  EXPECT_FALSE(s.edits[0].contains("vertex"));
  const std::set<int> pinned = anchor_vertices(s);
  EXPECT_EQ(pinned.count(v), 1u);
  // An anchor edit keeps the layout: the same patches, face by face.
  EXPECT_EQ(s.current.doc.value("layout", ""), "the layout of the design before, its anchors and patterns solved again");
  EXPECT_EQ(s.current.result.layout.face_patch, first_layout);
  EXPECT_EQ(s.revision, 1);
  EXPECT_EQ(edit_list(s)["edits"].size(), 1u);

  // Undo gives the first design back exactly, at once; redo the pinned one.
  ASSERT_TRUE(undo_edit(s));
  EXPECT_TRUE(s.edits.empty());
  EXPECT_EQ(anchor_vertices(s), before);
  EXPECT_EQ((s.current.result.membrane.V - membrane_before).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(s.solve_s, 0.0) << "not designed again";
  EXPECT_EQ(s.revision, 2);
  EXPECT_FALSE(undo_edit(s)) << "nothing left to undo";
  ASSERT_TRUE(redo_edit(s));
  EXPECT_EQ(anchor_vertices(s), pinned);
  EXPECT_FALSE(redo_edit(s));

  // Removing one of the design's own anchors: it is gone.
  const int chosen = *before.begin();
  apply_edit(s, {{"op", "remove_anchor"}, {"vertex", chosen}});
  EXPECT_EQ(anchor_vertices(s).count(chosen), 0u);
  EXPECT_EQ(anchor_vertices(s).count(v), 1u);
  EXPECT_EQ(s.edits.size(), 2u);
  // A new edit clears the redo stack.
  ASSERT_TRUE(undo_edit(s));
  apply_edit(s, {{"op", "set"}, {"delta", 0.035}});
  EXPECT_FALSE(redo_edit(s));
  EXPECT_DOUBLE_EQ(s.current.doc["params"]["delta_max"].get<double>(), 0.035);
  EXPECT_FALSE(s.current.doc.contains("layout")) << "a new delta lays the surface out anew";
}

TEST(EditSession, ABadEditChangesNothing) {
  EditSession s = open_edit_session(sail(), sail_options(), nullptr);
  const int nv = s.current.result.target.num_vertices();
  const std::set<int> before = anchor_vertices(s);
  const nlohmann::json bad[] = {
      {{"op", "pin_anchor"}, {"vertex", nv}},                       // out of range
      {{"op", "pin_anchor"}, {"vertex", -1}},
      {{"op", "pin_anchor"}, {"vertex", "3"}},
      {{"op", "pin_anchor"}, {"vertex", 1}, {"position", {0, 0, 0}}},  // both
      {{"op", "drop"}},
      {{"op", "move_anchor"}, {"from_vertex", 1}},                  // no "to"
      {{"op", "remove_seam"}, {"vertices", {1, 2}}},                 // no such added seam
      {{"op", "set"}, {"delta", "big"}},
      nlohmann::json::array(),
  };
  for (const auto& e : bad) {
    EXPECT_THROW(apply_edit(s, e), InvalidInputError) << e.dump();
    EXPECT_TRUE(s.edits.empty()) << e.dump();
    EXPECT_EQ(s.revision, 0) << e.dump();
    EXPECT_EQ(anchor_vertices(s), before) << e.dump();
  }
  try {
    apply_edit(s, {{"op", "pin_anchor"}, {"vertex", nv}});
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("0 to " + std::to_string(nv - 1)), std::string::npos) << e.what();
  }
}

TEST(EditSession, MoveAnchorStateAndSave) {
  CheckedDesignOptions o = sail_options();
  EditSession s = open_edit_session(sail(), o, nullptr);
  const std::set<int> before = anchor_vertices(s);
  const int v = central_vertex(s);
  // Pin the centre, then drag that anchor to the next interior vertex.
  apply_edit(s, {{"op", "pin_anchor"}, {"vertex", v}});
  const TriMesh& t = s.current.result.target;
  const Topology topo = build_topology(t);
  int w = -1;
  for (int u = 0; u < t.num_vertices(); ++u)
    if (u != v && !topo.boundary_vertex[u] && (w < 0 || (t.vertex(u) - t.vertex(v)).norm() < (t.vertex(w) - t.vertex(v)).norm()))
      w = u;
  apply_edit(s, {{"op", "move_anchor"}, {"from_vertex", v}, {"to_vertex", w}});
  ASSERT_TRUE(s.current.result.valid) << s.current.result.reason;
  const std::set<int> after = anchor_vertices(s);
  EXPECT_EQ(after.count(v), 0u);
  EXPECT_EQ(after.count(w), 1u);
  EXPECT_EQ(after.size(), before.size() + 1);
  const auto& params = s.current.doc["params"];
  EXPECT_EQ(params["pinned_anchors"].size(), 1u) << "the move took the pin back and pinned the new point";
  EXPECT_EQ(params["removed_anchors"].size(), 0u);

  // The state the page draws: every vertex, the view, an anchor vertex per anchor.
  const nlohmann::json st = session_state(s);
  const int nv = s.current.result.target.num_vertices(), nf = s.current.result.target.num_faces();
  EXPECT_EQ(st["vertices"].size(), 3u * nv);
  EXPECT_EQ(st["view"]["membrane"].size(), 3u * nv);
  EXPECT_EQ(st["view"]["faces"].size(), 3u * nf);
  EXPECT_EQ(st["anchor_vertex"].size(), s.current.result.anchors.size());
  EXPECT_EQ(st["anchor_vertex"].size() * 3, st["view"]["anchor_positions"].size());
  EXPECT_EQ(st["patches"].size(), static_cast<size_t>(s.current.result.summary.patches));
  EXPECT_TRUE(st["can_undo"].get<bool>());
  EXPECT_FALSE(st["can_redo"].get<bool>());
  EXPECT_EQ(st["edits"].size(), 2u);

  // Saving: the whole check, with the edit list; the same anchors as the preview.
  const CheckedDesign d = checked_session_design(s);
  EXPECT_EQ(d.edits["edits"].size(), 2u);
  ASSERT_TRUE(d.simulation.has_value()) << d.result.reason;
  ASSERT_TRUE(d.fabrication.has_value());
  std::set<int> saved;
  for (const Anchor& a : d.result.anchors) saved.insert(a.vertex);
  if (d.attempts == 1) {
    EXPECT_EQ(saved, after) << "the saved design is the previewed one when no retry ran";
  }
  EXPECT_TRUE(d.result.valid) << d.result.reason;
  EXPECT_LE(d.simulation->target_max_pct, 100 * o.params.delta_max + 1e-9);
}

TEST(EditSession, StartsFromAnEditList) {
  EditSession first = open_edit_session(sail(), sail_options(), nullptr);
  const int v = central_vertex(first);
  apply_edit(first, {{"op", "pin_anchor"}, {"vertex", v}});
  const EditSession again = open_edit_session(sail(), sail_options(), edit_list(first));
  EXPECT_EQ(anchor_vertices(again), anchor_vertices(first));
  EXPECT_EQ((again.current.result.membrane.V - first.current.result.membrane.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(open_edit_session(sail(), sail_options(), nlohmann::json{{"schema", 2}}), InvalidInputError);
  // Its edits can be undone (designed again: no earlier design is kept) and redone.
  EditSession resumed = open_edit_session(sail(), sail_options(), edit_list(first));
  ASSERT_TRUE(undo_edit(resumed));
  EXPECT_TRUE(resumed.edits.empty());
  EXPECT_EQ(anchor_vertices(resumed).count(v), 0u);
  ASSERT_TRUE(redo_edit(resumed));
  EXPECT_EQ(anchor_vertices(resumed), anchor_vertices(first));
}

// The undo history keeps the last 32 designs; undoing past them designs again,
// back to the first design.
TEST(EditSession, UndoPastTheKeptDesignsDesignsAgain) {
  EditSession s = open_edit_session(sail(), sail_options(), nullptr);
  const Eigen::MatrixX3d first = s.current.result.membrane.V;
  for (int i = 0; i < 34; ++i) apply_edit(s, {{"op", "set"}, {"cable_tension", 1.0 + 0.01 * i}});
  EXPECT_EQ(s.before.size(), 32u);
  int designed = 0;
  while (undo_edit(s)) designed += s.solve_s > 0;
  EXPECT_EQ(designed, 2) << "the two oldest edits had no kept design";
  EXPECT_TRUE(s.edits.empty());
  EXPECT_EQ((s.current.result.membrane.V - first).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(s.undone.size(), 34u);
}

namespace {

// Sum of |v - t|^2 of the equilibrium part of an anchored membrane (the
// developability relaxation taken off again), in units of the diagonal.
double equilibrium_error(const DesignResult& d, const AnchoredMembrane& m) {
  const Eigen::MatrixX3d eq = m.positions - (d.membrane.V - d.equilibrium.V);
  return (eq - d.target.V).rowwise().squaredNorm().sum() / (d.bbox_diagonal * d.bbox_diagonal);
}

std::vector<int> selected_of(const DesignResult& d) {
  std::vector<int> v;
  for (const Anchor& a : d.anchors)
    if (is_selected(a.kind)) v.push_back(a.vertex);
  return v;
}

}  // namespace

// The preview of an anchor edit (anchored_membrane): with the design's own
// anchors it gives the design's membrane back; a pinned anchor lowers the
// least-squares error (the design before is still a solution); the session
// does not change; with mirror symmetry the images come too; anything but an
// anchor edit is refused.
TEST(EditSession, PreviewIsTheMembraneTheEditedAnchorsHold) {
  EditSession s = open_edit_session(sail(), sail_options(), nullptr);
  const DesignResult& d = s.current.result;
  const std::vector<int> own = selected_of(d);
  const AnchoredMembrane same = anchored_membrane(d, s.base.params, own);
  EXPECT_LT((same.positions - d.membrane.V).rowwise().norm().maxCoeff(), 1e-4 * d.bbox_diagonal);
  EXPECT_EQ(same.anchors.size(), d.anchors.size());
  EXPECT_NEAR(same.max_deviation, (d.membrane.V - d.target.V).rowwise().norm().maxCoeff() / d.bbox_diagonal, 1e-4);

  const int v = central_vertex(s);
  std::vector<int> pinned = own;
  pinned.push_back(v);
  const AnchoredMembrane more = anchored_membrane(d, s.base.params, pinned);
  EXPECT_LE(equilibrium_error(d, more), equilibrium_error(d, same) * (1 + 1e-9));
  EXPECT_LT((more.positions.row(v) - d.membrane.V.row(v)).norm(), 0.05 * d.bbox_diagonal);

  const nlohmann::json p = preview_edit(s, {{"op", "pin_anchor"}, {"vertex", v}});
  std::set<int> shown = p["anchor_vertex"].get<std::set<int>>(), expected = anchor_vertices(s);
  expected.insert(v);
  EXPECT_EQ(shown, expected);
  EXPECT_EQ(p["membrane"].size(), 3u * d.target.num_vertices());
  EXPECT_NEAR(p["max_vertex_error_pct"].get<double>(), 100 * more.max_deviation, 1e-9);
  EXPECT_EQ(p["within_delta"].get<bool>(), more.max_deviation <= s.base.params.delta_max);
  EXPECT_EQ(s.revision, 0);
  EXPECT_TRUE(s.edits.empty());

  // Removing and moving one of the design's anchors.
  const int a = own.front();
  shown = preview_edit(s, {{"op", "remove_anchor"}, {"vertex", a}})["anchor_vertex"].get<std::set<int>>();
  expected = anchor_vertices(s);
  expected.erase(a);
  EXPECT_EQ(shown, expected);
  shown = preview_edit(s, {{"op", "move_anchor"}, {"from_vertex", a}, {"to_vertex", v}})["anchor_vertex"].get<std::set<int>>();
  expected.insert(v);
  EXPECT_EQ(shown, expected);

  for (const nlohmann::json& bad : {nlohmann::json{{"op", "set"}, {"delta", 0.02}},
                                    nlohmann::json{{"op", "pin_anchor"}, {"vertex", -1}},
                                    nlohmann::json{{"op", "pin_anchor"}, {"position", {0, 0, 0}}},
                                    nlohmann::json{{"op", "move_anchor"}, {"to_vertex", v}}, nlohmann::json("pin")})
    EXPECT_THROW(preview_edit(s, bad), InvalidInputError) << bad.dump();
  EXPECT_THROW(anchored_membrane(d, s.base.params, {d.target.num_vertices()}), InvalidInputError);

  // Symmetric: the pin comes with its mirror images, as the design pins them.
  EditSession sym = open_edit_session(sail(), velum::test::sail_options(), nullptr);
  ASSERT_TRUE(sym.current.result.surface && sym.current.result.surface->symmetry) << "sail4 is mirror-symmetric";
  const SymmetryGroup& group = *sym.current.result.surface->symmetry;
  const std::set<int> taken = anchor_vertices(sym);
  int w = central_vertex(sym);
  while (taken.count(w) || group.vertex_orbit(w).size() < 2) ++w;  // off the mirror planes
  const std::vector<int> orbit = group.vertex_orbit(w);
  shown = preview_edit(sym, {{"op", "pin_anchor"}, {"vertex", w}})["anchor_vertex"].get<std::set<int>>();
  for (int u : orbit) EXPECT_EQ(shown.count(u), 1u) << u;
}

// The page's vertex indices become positions: a seam taken out by a vertex,
// an added seam by its vertices.
TEST(EditSession, VertexIndicesBecomePositions) {
  const EditSession s = open_edit_session(sail(), sail_options(), nullptr);
  const TriMesh& t = s.current.result.target;
  const int v = central_vertex(s);
  const nlohmann::json e = resolved_edit(s, {{"op", "remove_seam"}, {"vertex", v}});
  EXPECT_FALSE(e.contains("vertex"));
  EXPECT_EQ(e["position"], nlohmann::json({t.V(v, 0), t.V(v, 1), t.V(v, 2)}));
  DesignParams p;
  apply_edits({{"schema", 1}, {"edits", {e}}}, p, "test");
  ASSERT_EQ(p.removed_seams.size(), 1u);
  EXPECT_EQ(p.removed_seams[0], t.vertex(v));
  const nlohmann::json seam = resolved_edit(s, {{"op", "add_seam"}, {"vertices", {0, v}}});
  EXPECT_EQ(seam["points"].size(), 2u);
  EXPECT_EQ(seam["points"][1], e["position"]);
  EXPECT_THROW(resolved_edit(s, {{"op", "remove_seam"}, {"vertex", t.num_vertices()}}), InvalidInputError);
}
