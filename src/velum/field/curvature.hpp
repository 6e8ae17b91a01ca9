#pragma once
// Principal curvatures per vertex by local quadric fits (the input of the
// cross field, field/cross_field.hpp).
#include <Eigen/Core>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

/// Principal curvatures per vertex: k1 >= k2 (signed), d1/d2 the unit
/// tangent directions of k1/k2 (#V by 3 each).
struct Curvature {
  Eigen::VectorXd k1, k2;
  Eigen::MatrixX3d d1, d2;
  /// #V weighted RMS height residual of the fit, relative to the mean 1-ring edge length.
  Eigen::VectorXd residual;
  /// #V rings of the neighbourhood the fit used (0: no fit, isolated vertex).
  Eigen::VectorXi rings;
};

struct CurvatureOptions {
  /// Ring neighbourhood of the local fit; 0 chooses from the mesh (2 on fine meshes, more on coarse).
  int rings = 0;
  /// With rings = 0: the neighbourhood grows ring by ring (from 2) until it
  /// holds at least this many vertices and the fit is well conditioned ...
  int min_points = 12;
  /// ... and its residual is at most `noise_tolerance` (relative to the mean
  /// 1-ring edge length: a noisy mesh gets a larger neighbourhood) ...
  double noise_tolerance = 0.05;
  /// ... or until it reaches this many rings.
  int max_rings = 4;
  /// Worker threads for the per-vertex fits (0 = hardware concurrency, at most 8).
  /// The result does not depend on it.
  int threads = 0;
};

/// Per-vertex principal curvatures and directions from a local quadric fit.
/// For each vertex v, the points of its ring neighbourhood are written in the
/// frame (e1, e2, n) of the area-weighted vertex normal n and the height
/// z = a x^2 + b xy + c y^2 + d x + e y is fitted by Gaussian-weighted least
/// squares; k1, k2 are the eigenvalues of the shape operator of that graph at
/// v (signed: positive where the surface bends towards n), d1, d2 their
/// directions projected into the tangent plane of n (d2 = n x d1). Vertices
/// with fewer than 5 usable neighbours get a 3-term fit (no tilt), fewer than
/// 3 get zero curvature. Deterministic for any thread count.
/// Throws InvalidInputError when t does not match m.
Curvature principal_curvatures(const TriMesh& m, const Topology& t, const CurvatureOptions& options = {});

namespace detail {

/// Per-vertex tangent frames: n = area-weighted normal, e1 = first usable
/// neighbour edge projected into the tangent plane, e2 = n x e1 (#V by 3 each).
void vertex_frames(const TriMesh& m, const Topology& t, Eigen::MatrixX3d& n, Eigen::MatrixX3d& e1,
                   Eigen::MatrixX3d& e2);

/// principal_curvatures with the frames given (n, e1, e2 as from vertex_frames).
Curvature curvatures_in_frames(const TriMesh& m, const Topology& t, const Eigen::MatrixX3d& n,
                               const Eigen::MatrixX3d& e1, const Eigen::MatrixX3d& e2,
                               const CurvatureOptions& options);

}  // namespace detail

}  // namespace velum
