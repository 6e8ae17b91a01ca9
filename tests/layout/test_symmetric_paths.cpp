// Symmetric path insertion (PathSystemOptions::symmetry): every insertion is
// an orbit, so the seams map onto themselves, paths that meet a mirror plane
// are their own mirror images or cross theirs orthogonally, and removing an
// orbit removes it whole.
#include <gtest/gtest.h>

#include <memory>

#include "velum/core/errors.hpp"
#include "velum/core/topology.hpp"
#include "velum/examples/shapes.hpp"
#include "velum/field/cross_field.hpp"
#include "velum/field/symmetric_field.hpp"
#include "velum/layout/path_system.hpp"
#include "velum/mesh/symmetry.hpp"

namespace velum {
namespace {

struct SymmetricCase {
  SymmetricMesh sm;
  Topology topo;
  CrossField field;
};

SymmetricCase make_case(const char* example, std::vector<SymmetryPlane> planes) {
  SymmetricCase c;
  c.sm = make_symmetric(make_example(example), planes);
  c.topo = build_topology(c.sm.mesh);
  c.field = compute_cross_field(c.sm.mesh, c.topo);
  symmetrize_field(c.field, c.sm.mesh, c.topo, c.sm.group);
  return c;
}

void expect_seams_symmetric(const PathSystem& ps, const Topology& t, const SymmetryGroup& g) {
  const auto& seam = ps.seam_edges();
  for (int e = 0; e < t.num_edges(); ++e) {
    if (!seam[e]) continue;
    for (const auto& el : g.elements) {
      const int img = t.find_edge(el.vertex[t.edges(e, 0)], el.vertex[t.edges(e, 1)]);
      ASSERT_GE(img, 0);
      EXPECT_TRUE(seam[img]) << "seam edge " << e << " has no mirror seam";
    }
  }
  EXPECT_LT(g.asymmetry(ps.vertices()), 1e-9);
}

TEST(SymmetricPaths, FieldIsSymmetric) {
  const SymmetricCase c = make_case("dome", {{Vec3::UnitX(), 0.0}, {Vec3::UnitY(), 0.0}});
  // The image of every cross is the cross at the image vertex: directions map to directions.
  for (size_t e = 0; e < c.sm.group.elements.size(); ++e) {
    const auto& g = c.sm.group.elements[e];
    for (int v = 0; v < c.sm.mesh.num_vertices(); ++v) {
      const Vec3 image = g.apply_direction(c.field.direction(v, 0));
      double best = -1;
      for (int k = 0; k < 4; ++k) best = std::max(best, image.dot(c.field.direction(g.vertex[v], k)));
      EXPECT_GT(best, std::cos(1e-6)) << "vertex " << v;
    }
  }
}

TEST(SymmetricPaths, InsertionsAreOrbits) {
  for (const auto& [example, planes] :
       std::vector<std::pair<const char*, std::vector<SymmetryPlane>>>{
           {"dome", {{Vec3::UnitX(), 0.0}, {Vec3::UnitY(), 0.0}}}, {"wave", {{Vec3::UnitX(), 0.0}}}}) {
    const SymmetricCase c = make_case(example, planes);
    PathSystemOptions o;
    o.symmetry = std::make_shared<const SymmetryGroup>(c.sm.group);
    PathSystem ps(c.sm.mesh, c.topo, c.field, o);
    int orbits = 0;
    for (int i = 0; i < 4; ++i) {
      const int before = ps.num_paths();
      if (!ps.insert_next().inserted) break;
      ++orbits;
      EXPECT_LE(ps.num_paths() - before, c.sm.group.order()) << example;
      expect_seams_symmetric(ps, c.topo, c.sm.group);
    }
    EXPECT_GE(orbits, 2) << example;
    // Removing an orbit removes all its paths and keeps the rest symmetric.
    const int n = ps.num_paths();
    const int orbit = ps.path_orbit(0);
    int members = 0;
    for (int i = 0; i < n; ++i) members += ps.path_orbit(i) == orbit;
    const std::vector<TracedPath> removed = ps.remove_orbit(0);
    EXPECT_EQ(static_cast<int>(removed.size()), members);
    EXPECT_EQ(ps.num_paths(), n - members);
    expect_seams_symmetric(ps, c.topo, c.sm.group);
    ps.insert_orbit(removed);
    EXPECT_EQ(ps.num_paths(), n);
    expect_seams_symmetric(ps, c.topo, c.sm.group);
  }
}

TEST(SymmetricPaths, MirrorPathMapsVerticesAndEdges) {
  const SymmetricCase c = make_case("wave", {{Vec3::UnitX(), 0.0}});
  PathSystemOptions o;
  o.symmetry = std::make_shared<const SymmetryGroup>(c.sm.group);
  PathSystem ps(c.sm.mesh, c.topo, c.field, o);
  ASSERT_TRUE(ps.insert_next().inserted);
  const TracedPath& p = ps.paths()[0];
  const TracedPath q = ps.mirror_path(p, 0);
  ASSERT_EQ(q.num_vertices(), p.num_vertices());
  for (int i = 0; i < p.num_vertices(); ++i) EXPECT_EQ(q.vertices[i], c.sm.group.elements[0].vertex[p.vertices[i]]);
  for (size_t i = 0; i < q.edges.size(); ++i)
    EXPECT_EQ(q.edges[i], c.topo.find_edge(q.vertices[i], q.vertices[(i + 1) % q.num_vertices()]));
  EXPECT_THROW(ps.mirror_path(p, 5), InvalidInputError);
}

}  // namespace
}  // namespace velum
