#pragma once
// Point-to-surface distance queries on a triangle mesh (an AABB tree over its
// faces, CGAL behind a pimpl) and the two-sided sampled distance used by every
// error metric (DESIGN.md "Metrics": Avg E / Max E, and the working mesh's
// distance to the input). All distances are in the mesh's own units; callers
// divide by the bbox diagonal.
#include <memory>
#include <optional>

#include "velum/core/mesh.hpp"

namespace velum {

/// The point of a mesh nearest to a query point.
struct ClosestPoint {
  Vec3 point = Vec3::Zero();  ///< on the surface
  int face = -1;              ///< face of the mesh that holds `point`
  double distance = 0;        ///< |query - point|
};

/// A ray or segment hit on a mesh.
struct RayHit {
  Vec3 point = Vec3::Zero();
  int face = -1;
  double t = 0;  ///< distance from the ray origin along the (unit) direction
};

/// Prefactored distance queries against one triangle mesh: the AABB tree (and
/// its search tree for closest points) is built once in the constructor, so
/// all const queries are safe to run concurrently from several threads. The
/// mesh is copied in; it needs no topology checks (soups are fine), but it
/// must have at least one non-degenerate face.
class DistanceQuery {
public:
  /// Throws InvalidInputError when m has no faces, an index is out of range or
  /// a coordinate is not finite.
  explicit DistanceQuery(const TriMesh& m);
  ~DistanceQuery();
  DistanceQuery(DistanceQuery&&) noexcept;
  DistanceQuery& operator=(DistanceQuery&&) noexcept;
  DistanceQuery(const DistanceQuery&) = delete;
  DistanceQuery& operator=(const DistanceQuery&) = delete;

  int num_faces() const;

  /// Closest point on the mesh to p, and the face holding it.
  ClosestPoint closest_point(const Vec3& p) const;
  /// Unsigned distance from p to the mesh.
  double distance(const Vec3& p) const;
  /// #P distances for the #P by 3 points P. Runs on `threads` threads (0 = all
  /// hardware threads); results do not depend on the thread count.
  Eigen::VectorXd distances(const Eigen::MatrixX3d& P, int threads = 0) const;
  /// #P by 3 closest points and #P face ids for the #P by 3 points P.
  void closest_points(const Eigen::MatrixX3d& P, Eigen::MatrixX3d& closest, Eigen::VectorXi& faces,
                      int threads = 0) const;

  /// True when the closed segment [a, b] touches the mesh (an endpoint lying
  /// on the surface counts: trim the segment to test a rope leaving an anchor).
  /// Exact predicate. a == b tests the point.
  bool segment_intersects(const Vec3& a, const Vec3& b) const;
  /// Number of faces the segment [a, b] touches (a point on an edge counts for
  /// every face sharing it).
  int segment_intersection_count(const Vec3& a, const Vec3& b) const;
  /// First hit of the ray origin + t * direction, t >= t_min (direction need
  /// not be unit; t is measured in units of |direction| normalized to 1).
  /// Throws InvalidInputError for a zero direction.
  std::optional<RayHit> first_ray_hit(const Vec3& origin, const Vec3& direction, double t_min = 0) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// How the surfaces are sampled for two_sided_distance.
struct DistanceOptions {
  /// Approximate number of face samples per surface. Face f gets a k_f by k_f
  /// barycentric lattice (k_f^2 sub-triangles, one sample at each centroid)
  /// with k_f = ceil(sqrt(target_samples * area_f / total_area)), at least 1
  /// and at most max_lattice. Deterministic (no random numbers).
  int target_samples = 50000;
  /// Cap on k_f for one face.
  int max_lattice = 64;
  /// Also sample every vertex (counts for the max only; the mean is the
  /// area-weighted midpoint rule over the sub-triangles).
  bool include_vertices = true;
  /// Threads for the queries (0 = all hardware threads).
  int threads = 0;
  bool operator==(const DistanceOptions&) const = default;
};

/// Sample points of a surface: #S by 3 points and #S weights (area of the
/// sub-triangle for face samples, 0 for vertex samples).
struct SurfaceSamples {
  Eigen::MatrixX3d points;
  Eigen::VectorXd weights;
};
/// Deterministic samples of m as described in DistanceOptions.
SurfaceSamples sample_surface(const TriMesh& m, const DistanceOptions& options = {});

/// Distance from the samples of one surface to another.
struct OneSidedDistance {
  double mean = 0;            ///< area-weighted mean
  double max = 0;             ///< max over all samples
  Vec3 max_point = Vec3::Zero();  ///< the sample where the max is reached
  int samples = 0;
};
/// Distance from `from` (sampled) to the surface of `to`.
OneSidedDistance one_sided_distance(const TriMesh& from, const DistanceQuery& to, const DistanceOptions& options = {});

/// Two-sided sampled distance between two surfaces, absolute units.
struct HausdorffResult {
  OneSidedDistance a_to_b;  ///< samples of A against the surface of B
  OneSidedDistance b_to_a;
  double hausdorff = 0;     ///< max(a_to_b.max, b_to_a.max)
};
/// Samples A and B (vertices + face lattices) and measures each against the
/// other's AABB tree. Throws InvalidInputError for empty meshes.
HausdorffResult two_sided_distance(const TriMesh& a, const TriMesh& b, const DistanceOptions& options = {});
/// Same, reusing already built queries of A and B.
HausdorffResult two_sided_distance(const TriMesh& a, const DistanceQuery& qa, const TriMesh& b,
                                   const DistanceQuery& qb, const DistanceOptions& options = {});

}  // namespace velum
