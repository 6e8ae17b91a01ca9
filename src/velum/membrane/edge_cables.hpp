#pragma once
// Edge cables between anchors (EdgeModel::Cable, membrane_model.hpp): the
// boundary loops of the mesh cut at the anchors into spans, each a cable
// segment with its polyline, length, sag and tensions, for reports and
// exports (edges.obj, anchors.csv).
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/membrane/membrane_model.hpp"

namespace velum {

/// One cable segment along a boundary loop, between consecutive anchors.
/// Lengths and tensions are in the units of the mesh (tension per unit
/// prestress is a length: multiply by the prestress p to get a force, and
/// by the diagonal too when the mesh is the diagonal-1 copy).
struct CableSpan {
  int loop = -1;                 ///< index in Topology::boundary_loops; -1 for a seam cable
  int seam_cable = -1;           ///< index in MembraneModelOptions::seam_cables; -1 for an edge cable
  /// Vertex ids along the loop (its orientation) from start_anchor to
  /// end_anchor, both included. A loop with a single anchor gives one span
  /// that starts and ends at it; a loop without anchor one closed ring that
  /// starts at the loop's first vertex and repeats it at the end.
  std::vector<int> vertices;
  int start_anchor = -1;         ///< vertex id; -1 for a ring without anchor
  int end_anchor = -1;           ///< vertex id; -1 for a ring without anchor
  double length = 0;             ///< polyline length at the given positions
  double chord = 0;              ///< |x_end - x_start| (0 for a closed span)
  /// Max distance of the polyline's vertices from the chord segment
  /// [x_start, x_end] (from x_start when the span closes on itself).
  double sag = 0;
  double nominal_tension = 0;    ///< T / p (options.cable_tension, or the seam cable's tension)
  /// Per segment (vertices.size() - 1): force density per unit prestress
  /// c_e = (T/p) / len_e (target length; dimensionless), and the tension per
  /// unit prestress c_e |x_i - x_j| at the given positions (a length; equal
  /// to T/p up to the segment's strain against the target).
  std::vector<double> force_density, tension;
  double max_tension = 0;        ///< max of tension
  double mean_tension = 0;       ///< length-weighted mean of tension
};

/// The cable spans of a membrane: every cable loop of topo (loop_support
/// Cable) and every seam cable with a tension, cut at the anchors on it
/// (other anchors are ignored; duplicates are allowed). Empty when no loop
/// has a cable and there is no seam cable. target: the mesh the
/// model is built on (its edge lengths give the force densities);
/// positions: #V by 3 equilibrium positions in the same units. Throws
/// InvalidInputError for out-of-range anchors, mismatched sizes or bad
/// options.
std::vector<CableSpan> cable_spans(const TriMesh& target, const Topology& topo, const MembraneModelOptions& options,
                                   const std::vector<int>& anchors, const Eigen::MatrixX3d& positions);

}  // namespace velum
