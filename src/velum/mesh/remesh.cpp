// Isotropic remeshing with CGAL::Polygon_mesh_processing::isotropic_remeshing
// on a Surface_mesh (Epick). Boundary loops are patch borders, hence always
// constrained edges for CGAL: never flipped, split/collapsed along the border.
// Geometric corners of the boundary are pinned (vertex constraints) so that
// collapses and relaxation cannot cut them off.
#include "velum/mesh/remesh.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"
#include "velum/core/topology.hpp"

namespace velum {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using EdgeIndex = Mesh::Edge_index;
using FaceIndex = Mesh::Face_index;
namespace PMP = CGAL::Polygon_mesh_processing;

Mesh to_cgal(const TriMesh& m) {
  Mesh mesh;
  mesh.reserve(m.num_vertices(), 3 * m.num_faces() / 2 + m.num_vertices(), m.num_faces());
  std::vector<VertexIndex> vs(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) vs[v] = mesh.add_vertex(Point(m.V(v, 0), m.V(v, 1), m.V(v, 2)));
  for (int f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) < 0 || m.F(f, k) >= m.num_vertices())
        throw InvalidInputError("remesh_isotropic: face " + std::to_string(f) + " has vertex index " +
                                std::to_string(m.F(f, k)) + " out of range");
    const FaceIndex fi = mesh.add_face(vs[m.F(f, 0)], vs[m.F(f, 1)], vs[m.F(f, 2)]);
    if (fi == Mesh::null_face())
      throw TopologyError("remesh_isotropic: face " + std::to_string(f) +
                          " makes the mesh non-manifold or inconsistently oriented (clean the surface first)");
  }
  return mesh;
}

TriMesh from_cgal(Mesh& mesh) {
  mesh.collect_garbage();
  std::vector<int> id(mesh.number_of_vertices(), -1);
  int nv = 0;
  for (VertexIndex v : mesh.vertices())
    if (!mesh.is_isolated(v)) id[v.idx()] = nv++;
  TriMesh out;
  out.V.resize(nv, 3);
  for (VertexIndex v : mesh.vertices()) {
    if (id[v.idx()] < 0) continue;
    const Point& p = mesh.point(v);
    out.V.row(id[v.idx()]) << p.x(), p.y(), p.z();
  }
  out.F.resize(mesh.number_of_faces(), 3);
  int f = 0;
  for (FaceIndex fi : mesh.faces()) {
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(fi), mesh)) {
      if (k < 3) out.F(f, k) = id[v.idx()];
      ++k;
    }
    if (k != 3) throw SolverError("remesh_isotropic: output face " + std::to_string(f) + " is not a triangle");
    ++f;
  }
  return out;
}

/// Boundary vertices where the boundary turns by more than `turn_deg`.
std::vector<char> boundary_corners(const TriMesh& m, const Topology& t, double turn_deg) {
  std::vector<char> corner(m.num_vertices(), 0);
  const double cos_limit = std::cos(turn_deg * kPi / 180.0);
  for (const auto& loop : t.boundary_loops) {
    const int n = static_cast<int>(loop.size());
    for (int i = 0; i < n; ++i) {
      const Vec3 a = m.vertex(loop[(i + n - 1) % n]), b = m.vertex(loop[i]), c = m.vertex(loop[(i + 1) % n]);
      const Vec3 e0 = b - a, e1 = c - b;
      const double l = e0.norm() * e1.norm();
      if (l > 0 && e0.dot(e1) / l < cos_limit) corner[loop[i]] = 1;
    }
  }
  return corner;
}

}  // namespace

double sliver_fraction(const TriMesh& m, double angle_deg) {
  if (m.num_faces() == 0) return 0;
  const double limit = angle_deg * kPi / 180.0;
  int bad = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    double amin = kPi;
    for (int k = 0; k < 3; ++k) amin = std::min(amin, corner_angle(m, f, k));
    if (amin < limit) ++bad;
  }
  return double(bad) / m.num_faces();
}

RemeshResult remesh_isotropic(const TriMesh& m, const RemeshOptions& options) {
  const double L = options.target_edge_length;
  if (!(L > 0) || !std::isfinite(L))
    throw InvalidInputError("remesh_isotropic: target_edge_length must be positive, got " + std::to_string(L));
  if (options.iterations < 1 || options.relaxation_steps < 0)
    throw InvalidInputError("remesh_isotropic: iterations must be >= 1 and relaxation_steps >= 0");
  if (m.num_faces() == 0) throw InvalidInputError("remesh_isotropic: the mesh has no faces");
  const double area = face_areas(m).sum();
  const double expected_faces = 4.0 * area / (std::sqrt(3.0) * L * L);
  if (expected_faces > 2e7)
    throw InvalidInputError("remesh_isotropic: target edge length " + std::to_string(L) + " would give about " +
                            std::to_string(static_cast<long long>(expected_faces)) + " faces (limit 20 million)");

  const Topology topo = build_topology(m);
  RemeshResult r;
  r.vertices_before = m.num_vertices();
  r.faces_before = m.num_faces();
  r.min_angle_before_deg = min_angle_deg(m);
  r.sliver_fraction_before = sliver_fraction(m);

  Mesh mesh = to_cgal(m);
  auto vcm = mesh.add_property_map<VertexIndex, bool>("v:velum_constrained", false).first;
  const std::vector<char> corner = boundary_corners(m, topo, options.boundary_corner_angle_deg);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (corner[v]) vcm[VertexIndex(v)] = true;

  auto np = PMP::parameters::number_of_iterations(options.iterations)
                .number_of_relaxation_steps(options.relaxation_steps)
                .vertex_is_constrained_map(vcm);
  if (options.keep_boundary_vertices) {
    auto ecm = mesh.add_property_map<EdgeIndex, bool>("e:velum_constrained", false).first;
    std::vector<EdgeIndex> border;
    for (EdgeIndex e : mesh.edges())
      if (mesh.is_border(e)) border.push_back(e);
    PMP::split_long_edges(border, L, mesh, PMP::parameters::edge_is_constrained_map(ecm));
    for (EdgeIndex e : mesh.edges())
      if (mesh.is_border(e)) ecm[e] = true;
    PMP::isotropic_remeshing(mesh.faces(), L, mesh, np.edge_is_constrained_map(ecm).protect_constraints(true));
  } else {
    // Border edges are split (at midpoints) and collapsed (into an endpoint)
    // but border vertices are not relaxed: CGAL 5.5 relaxes them towards the
    // midpoint of their neighbours, never projects them back, and ignores the
    // vertex constraints while doing so, which shrinks the boundary and moves
    // pinned corners. So the border vertices stay on the input polyline.
    PMP::isotropic_remeshing(mesh.faces(), L, mesh, np.relax_constraints(false));
  }

  r.mesh = from_cgal(mesh);
  r.vertices_after = r.mesh.num_vertices();
  r.faces_after = r.mesh.num_faces();
  r.min_angle_after_deg = min_angle_deg(r.mesh);
  r.sliver_fraction_after = sliver_fraction(r.mesh);
  const Topology t2 = build_topology(r.mesh);
  r.mean_edge_length_after = mean_edge_length(r.mesh, t2);
  return r;
}

WorkingMeshResult working_mesh(const TriMesh& input, const WorkingMeshOptions& options) {
  if (input.num_faces() == 0) throw InvalidInputError("working_mesh: the mesh has no faces");
  if (options.max_vertices < 3 || options.target_vertices < 3)
    throw InvalidInputError("working_mesh: max_vertices and target_vertices must be >= 3");
  if (options.edge_length_rel < 0)
    throw InvalidInputError("working_mesh: edge_length_rel must be >= 0, got " +
                            std::to_string(options.edge_length_rel));
  WorkingMeshResult w;
  const double slivers = sliver_fraction(input, options.sliver_angle_deg);
  const bool too_fine = input.num_vertices() > options.max_vertices;
  const bool bad_shape = slivers > options.max_sliver_fraction;
  char buf[256];
  switch (options.mode) {
    case WorkingMeshMode::skip:
      w.reason = "remeshing skipped on request";
      break;
    case WorkingMeshMode::force:
      w.remeshed = true;
      w.reason = "remeshing forced on request";
      break;
    case WorkingMeshMode::automatic:
      if (too_fine) {
        std::snprintf(buf, sizeof buf, "remeshed: %d vertices > %d", input.num_vertices(), options.max_vertices);
        w.remeshed = true;
      } else if (bad_shape) {
        std::snprintf(buf, sizeof buf, "remeshed: %.2f%% of the faces have an angle below %g degrees (limit %.2f%%)",
                      100 * slivers, options.sliver_angle_deg, 100 * options.max_sliver_fraction);
        w.remeshed = true;
      } else {
        std::snprintf(buf, sizeof buf, "kept the input: %d vertices, %.2f%% of the faces below %g degrees",
                      input.num_vertices(), 100 * slivers, options.sliver_angle_deg);
      }
      w.reason = buf;
      break;
  }
  if (!w.remeshed) {
    w.mesh = input;
    w.remesh.mesh = input;
    w.remesh.vertices_before = w.remesh.vertices_after = input.num_vertices();
    w.remesh.faces_before = w.remesh.faces_after = input.num_faces();
    w.remesh.min_angle_before_deg = w.remesh.min_angle_after_deg = min_angle_deg(input);
    w.remesh.sliver_fraction_before = w.remesh.sliver_fraction_after = slivers;
    const Topology t = build_topology(input);
    w.remesh.mean_edge_length_after = mean_edge_length(input, t);
    return w;
  }

  double L = options.edge_length_rel * bbox_diagonal(input.V);
  if (L <= 0) {
    // The median edge length ignores the long sides of slivers; lengthen it
    // when needed so an isotropic mesh of the same area has target_vertices
    // vertices (#V ~ #F/2 ~ 2 area / (sqrt(3) L^2)).
    const Topology t = build_topology(input);
    Eigen::VectorXd len = edge_lengths(input, t);
    std::nth_element(len.data(), len.data() + len.size() / 2, len.data() + len.size());
    const double median = len(len.size() / 2);
    const double area = face_areas(input).sum();
    const double coarse = std::sqrt(2.0 * area / (std::sqrt(3.0) * options.target_vertices));
    L = too_fine ? std::max(median, coarse) : median;
  }
  RemeshOptions ro;
  ro.target_edge_length = L;
  ro.iterations = options.iterations;
  w.remesh = remesh_isotropic(input, ro);
  w.mesh = w.remesh.mesh;
  w.target_edge_length = L;
  w.distance_to_input = two_sided_distance(w.mesh, input, options.distance);
  return w;
}

}  // namespace velum
