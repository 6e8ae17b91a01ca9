// AABB tree of CGAL over the mesh's triangles (Epick: exact predicates for the
// segment tests, double constructions for closest points). The tree and its
// closest-point search tree are built eagerly so that queries never mutate it.
#include "velum/mesh/distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "velum/core/errors.hpp"
#include "velum/core/parallel.hpp"

namespace velum {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Segment = K::Segment_3;
using Ray = K::Ray_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Point to_point(const Vec3& p) { return Point(p.x(), p.y(), p.z()); }
Vec3 to_vec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

bool finite(const Vec3& p) { return p.allFinite(); }

}  // namespace

struct DistanceQuery::Impl {
  std::vector<Triangle> triangles;
  std::vector<int> face_ids;  ///< triangle index -> face of the input mesh
  Tree tree;

  int face_of(Iterator it) const { return face_ids[static_cast<std::size_t>(it - triangles.begin())]; }
};

DistanceQuery::DistanceQuery(const TriMesh& m) : impl_(std::make_unique<Impl>()) {
  if (m.num_faces() == 0) throw InvalidInputError("DistanceQuery: the mesh has no faces");
  for (int v = 0; v < m.num_vertices(); ++v)
    if (!m.V.row(v).allFinite())
      throw InvalidInputError("DistanceQuery: vertex " + std::to_string(v) + " has a non-finite coordinate");
  impl_->triangles.reserve(m.num_faces());
  impl_->face_ids.reserve(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) < 0 || m.F(f, k) >= m.num_vertices())
        throw InvalidInputError("DistanceQuery: face " + std::to_string(f) + " has vertex index " +
                                std::to_string(m.F(f, k)) + " out of range");
    const Point a = to_point(m.vertex(m.F(f, 0))), b = to_point(m.vertex(m.F(f, 1))), c = to_point(m.vertex(m.F(f, 2)));
    // Exactly degenerate triangles break the closest-point construction; an
    // edge of a degenerate face is always shared by a neighbour or is a
    // zero-area boundary sliver, so dropping them does not change distances
    // except to such slivers.
    if (CGAL::collinear(a, b, c)) continue;
    impl_->triangles.emplace_back(a, b, c);
    impl_->face_ids.push_back(f);
  }
  if (impl_->triangles.empty())
    throw InvalidInputError("DistanceQuery: all " + std::to_string(m.num_faces()) + " faces are degenerate");
  impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

DistanceQuery::~DistanceQuery() = default;
DistanceQuery::DistanceQuery(DistanceQuery&&) noexcept = default;
DistanceQuery& DistanceQuery::operator=(DistanceQuery&&) noexcept = default;

int DistanceQuery::num_faces() const { return static_cast<int>(impl_->triangles.size()); }

ClosestPoint DistanceQuery::closest_point(const Vec3& p) const {
  if (!finite(p)) throw InvalidInputError("DistanceQuery::closest_point: query point is not finite");
  const auto [point, id] = impl_->tree.closest_point_and_primitive(to_point(p));
  ClosestPoint r;
  r.point = to_vec(point);
  r.face = impl_->face_of(id);
  r.distance = (r.point - p).norm();
  return r;
}

double DistanceQuery::distance(const Vec3& p) const { return closest_point(p).distance; }

Eigen::VectorXd DistanceQuery::distances(const Eigen::MatrixX3d& P, int threads) const {
  Eigen::VectorXd d(P.rows());
  parallel_for(static_cast<int>(P.rows()), threads, [&](int i) { d(i) = distance(P.row(i).transpose()); }, 2048);
  return d;
}

void DistanceQuery::closest_points(const Eigen::MatrixX3d& P, Eigen::MatrixX3d& closest, Eigen::VectorXi& faces,
                                   int threads) const {
  closest.resize(P.rows(), 3);
  faces.resize(P.rows());
  parallel_for(static_cast<int>(P.rows()), threads, [&](int i) {
    const ClosestPoint c = closest_point(P.row(i).transpose());
    closest.row(i) = c.point.transpose();
    faces(i) = c.face;
  }, 2048);
}

bool DistanceQuery::segment_intersects(const Vec3& a, const Vec3& b) const {
  if (!finite(a) || !finite(b)) throw InvalidInputError("DistanceQuery::segment_intersects: endpoint is not finite");
  if (a == b) return impl_->tree.do_intersect(to_point(a));
  return impl_->tree.do_intersect(Segment(to_point(a), to_point(b)));
}

int DistanceQuery::segment_intersection_count(const Vec3& a, const Vec3& b) const {
  if (!finite(a) || !finite(b))
    throw InvalidInputError("DistanceQuery::segment_intersection_count: endpoint is not finite");
  if (a == b) return static_cast<int>(impl_->tree.number_of_intersected_primitives(to_point(a)));
  return static_cast<int>(impl_->tree.number_of_intersected_primitives(Segment(to_point(a), to_point(b))));
}

std::optional<RayHit> DistanceQuery::first_ray_hit(const Vec3& origin, const Vec3& direction, double t_min) const {
  if (!finite(origin) || !finite(direction) || !std::isfinite(t_min))
    throw InvalidInputError("DistanceQuery::first_ray_hit: origin, direction or t_min is not finite");
  const double len = direction.norm();
  if (!(len > 0)) throw InvalidInputError("DistanceQuery::first_ray_hit: zero direction");
  const Vec3 dir = direction / len;
  const Vec3 start = origin + t_min * dir;
  const Ray ray(to_point(start), K::Vector_3(dir.x(), dir.y(), dir.z()));
  const auto hit = impl_->tree.first_intersection(ray);
  if (!hit) return std::nullopt;
  Vec3 p;
  if (const Point* q = boost::get<Point>(&hit->first)) {
    p = to_vec(*q);
  } else if (const Segment* s = boost::get<Segment>(&hit->first)) {
    // The ray runs in the plane of the triangle: its first point is the nearer end.
    const Vec3 p0 = to_vec(s->source()), p1 = to_vec(s->target());
    p = (p0 - start).dot(dir) <= (p1 - start).dot(dir) ? p0 : p1;
  } else {
    return std::nullopt;
  }
  RayHit r;
  r.point = p;
  r.face = impl_->face_of(hit->second);
  r.t = (p - origin).dot(dir);
  return r;
}

SurfaceSamples sample_surface(const TriMesh& m, const DistanceOptions& options) {
  if (m.num_faces() == 0) throw InvalidInputError("sample_surface: the mesh has no faces");
  if (options.target_samples < 1 || options.max_lattice < 1)
    throw InvalidInputError("sample_surface: target_samples and max_lattice must be >= 1");
  const int nf = m.num_faces();
  std::vector<double> area(nf);
  double total = 0;
  for (int f = 0; f < nf; ++f) {
    const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
    area[f] = 0.5 * (b - a).cross(c - a).norm();
    total += area[f];
  }
  std::vector<int> lattice(nf, 1);
  long long count = options.include_vertices ? m.num_vertices() : 0;
  for (int f = 0; f < nf; ++f) {
    const double want = total > 0 ? std::sqrt(options.target_samples * area[f] / total) : 1.0;
    lattice[f] = std::clamp(static_cast<int>(std::ceil(want)), 1, options.max_lattice);
    count += static_cast<long long>(lattice[f]) * lattice[f];
  }
  SurfaceSamples s;
  s.points.resize(count, 3);
  s.weights.setZero(count);
  long long i = 0;
  if (options.include_vertices)
    for (int v = 0; v < m.num_vertices(); ++v) s.points.row(i++) = m.V.row(v);
  for (int f = 0; f < nf; ++f) {
    const Vec3 a = m.vertex(m.F(f, 0)), b = m.vertex(m.F(f, 1)), c = m.vertex(m.F(f, 2));
    const int k = lattice[f];
    const double w = area[f] / (double(k) * k);
    // Sub-triangles of the k-lattice: "up" ones with corners (i,j),(i+1,j),(i,j+1)
    // -> centroid (i+1/3, j+1/3)/k, "down" ones (i+1,j),(i+1,j+1),(i,j+1) -> (i+2/3, j+2/3)/k.
    for (int p = 0; p < k; ++p)
      for (int q = 0; q + p < k; ++q) {
        for (int down = 0; down < 2; ++down) {
          if (down && p + q + 1 >= k) continue;
          const double off = down ? 2.0 / 3.0 : 1.0 / 3.0;
          const double u = (p + off) / k, v = (q + off) / k;
          s.points.row(i) = ((1 - u - v) * a + u * b + v * c).transpose();
          s.weights(i) = w;
          ++i;
        }
      }
  }
  return s;
}

OneSidedDistance one_sided_distance(const TriMesh& from, const DistanceQuery& to, const DistanceOptions& options) {
  const SurfaceSamples s = sample_surface(from, options);
  const Eigen::VectorXd d = to.distances(s.points, options.threads);
  OneSidedDistance r;
  r.samples = static_cast<int>(d.size());
  const double wsum = s.weights.sum();
  r.mean = wsum > 0 ? s.weights.dot(d) / wsum : d.mean();
  Eigen::Index imax = 0;
  r.max = d.maxCoeff(&imax);
  r.max_point = s.points.row(imax).transpose();
  return r;
}

HausdorffResult two_sided_distance(const TriMesh& a, const DistanceQuery& qa, const TriMesh& b,
                                   const DistanceQuery& qb, const DistanceOptions& options) {
  HausdorffResult r;
  r.a_to_b = one_sided_distance(a, qb, options);
  r.b_to_a = one_sided_distance(b, qa, options);
  r.hausdorff = std::max(r.a_to_b.max, r.b_to_a.max);
  return r;
}

HausdorffResult two_sided_distance(const TriMesh& a, const TriMesh& b, const DistanceOptions& options) {
  if (a.num_faces() == 0 || b.num_faces() == 0)
    throw InvalidInputError("two_sided_distance: mesh " + std::string(a.num_faces() == 0 ? "A" : "B") +
                            " has no faces");
  const DistanceQuery qa(a), qb(b);
  return two_sided_distance(a, qa, b, qb, options);
}

}  // namespace velum
