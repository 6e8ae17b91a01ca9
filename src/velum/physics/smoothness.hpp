#pragma once
// Smoothness of a surface against its target (DESIGN.md "Metrics":
// Smoothness; the gate of a solved patch in "Verdict and refinement").
// A tensioned fabric is smooth: pleats and folds that let a patch reach a
// low stretch within delta would be pulled out by the prestress, so the
// flat pattern would not take the reported shape.
//
// The measure is the bend of every interior edge: the angle between the
// normals of its two faces, in degrees (0 = flat hinge), compared with the
// edge's reference bend: its bend in the target or, when larger, in the
// membrane in equilibrium (the shape the prestressed fabric takes between
// its anchors: physics, not a pleat). The rule, with the defaults below: an
// edge is creased when its extra bend, bend - reference bend, exceeds both
// crease_allowance_deg and crease_ratio x the reference bend (a crease the
// target already has is not one the relaxation made, and on a coarse mesh a
// smooth developable surface may bend an edge twice as much as a doubly
// curved target did; a fold or pleat the relaxation made is a crease however
// sharp the target is elsewhere), unless it touches an exempt vertex (an anchor: the
// membrane is pointed there, as every tent is) or one of its neighbours. A
// set of edges (a patch: its interior edges and its seam edges; the whole
// surface: all interior edges) is smooth when
//   creased share <= max_crease_share   and
//   mean bend <= mean_factor x the mean reference bend + mean_slack_deg,
// both means over the set's edges that are not features of the target (a
// ridge, valley or groin: target bend over feature_angle_deg, judged by the
// crease rule alone, so sharp valleys that the relaxation softens cannot
// hide crumpled lobes in the mean), the mean rule only for sets of at least
// min_edges_for_mean such edges (the mean of a few edges says nothing: a
// small patch is judged by its creases).
#include <vector>

#include <Eigen/Core>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

struct SmoothnessOptions {
  double crease_allowance_deg = 10.0;
  /// ... and by more than crease_ratio x its reference bend.
  double crease_ratio = 1.0;
  double max_crease_share = 0.005;
  double mean_factor = 1.25;
  double mean_slack_deg = 0.25;
  int min_edges_for_mean = 60;
  /// Edges bending more than this in the target are its features (the
  /// default is DesignParams::crease_angle_deg's, the angle of a cabled seam).
  double feature_angle_deg = 25.0;
  /// Vertices (e.g. the anchors) around which no edge counts as creased:
  /// the edges with an end at such a vertex or at one of its neighbours.
  std::vector<int> exempt_vertices;
};

/// Bend statistics of one set of edges, in degrees.
struct SmoothnessStats {
  int edges = 0;                ///< interior edges measured
  int creased = 0;              ///< of them, creased by the rule
  int feature_edges = 0;        ///< of them, features of the target (feature_angle_deg)
  double crease_share = 0;      ///< creased / edges
  double mean_deg = 0;          ///< of the surface, edges that are not features
  double p99_deg = 0, max_deg = 0;  ///< of the surface, all edges
  double reference_mean_deg = 0;    ///< reference bends, edges that are not features
  double reference_p99_deg = 0;     ///< reference bends, all edges
  double mean_limit_deg = 0;    ///< mean_factor x reference_mean_deg + mean_slack_deg
  bool smooth = true;
};

struct SmoothnessResult {
  SmoothnessStats surface;              ///< all interior edges
  std::vector<SmoothnessStats> patches; ///< by patch id (0 .. max id); empty without face_patch
  Eigen::VectorXd bend_deg;             ///< #E bend of each edge of V (0 on boundary edges)
  Eigen::VectorXd reference_bend_deg;   ///< #E reference bend of each edge
};

/// The extra bend (degrees) over a reference bend beyond which an edge is
/// creased: max(crease_allowance_deg, crease_ratio x reference_deg).
double crease_limit_deg(double reference_deg, const SmoothnessOptions& options);

/// Angle between the normals of faces (a, b, c) and (b, a, d) on the hinge
/// a-b, signed (positive when d lies below the plane of a, b, c), radians.
double dihedral_angle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// #E bend of each interior edge of (V, topology's faces F), degrees; 0 on
/// boundary edges and at degenerate faces.
Eigen::VectorXd edge_bends_deg(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Topology& topology);

/// Measures V (#V by 3) against target_V and, when given, the membrane
/// (#V by 3, or empty: the target alone), all with connectivity F and
/// topology; face_patch (#F, or empty) gives the per-patch statistics.
/// Throws InvalidInputError for mismatched sizes.
SmoothnessResult measure_smoothness(const Eigen::MatrixX3d& V, const Eigen::MatrixX3d& target_V,
                                    const Eigen::MatrixX3i& F, const Topology& topology,
                                    const Eigen::VectorXi& face_patch = {}, const SmoothnessOptions& options = {},
                                    const Eigen::MatrixX3d& membrane_V = {});

}  // namespace velum
