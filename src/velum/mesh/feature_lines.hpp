#pragma once
// Feature lines of a surface (issue 20, "ridge and valley cables"): chains of
// crease edges, where the dihedral angle between the two faces is large. A
// groined vault folds along its valleys; a membrane can only hold such a fold
// with a cable in the seam along it (membrane_model.hpp, SeamCable).
//
// Edges whose faces' normals differ by more than min_angle_deg are crease
// edges. They are chained into lines through vertices where exactly two meet;
// where more meet (a junction), each edge continues with the most nearly
// opposite one (within max_turn_deg), so lines cross at a junction rather than
// end there. Lines shorter than min_length are dropped.
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

struct FeatureLineOptions {
  double min_angle_deg = 25.0;  ///< dihedral angle (between face normals) of a crease edge
  double max_turn_deg = 40.0;   ///< a line continues through a junction only this far from straight
  double min_length = 0.05;     ///< fraction of the bbox diagonal
  /// crease_seams: an end inside the surface is carried on to the boundary
  /// (extend_to_boundary) turning less than this at each vertex...
  double extend_turn_deg = 45.0;
  /// ...and adding at most this length per line (fraction of the bbox diagonal).
  double extend_length = 0.5;
};

enum class FeatureKind { Ridge, Valley, Mixed };
const char* feature_kind_name(FeatureKind k);

struct FeatureLine {
  std::vector<int> vertices;  ///< in order; a closed line does not repeat its first vertex
  std::vector<int> edges;     ///< between consecutive vertices (closed: the last one back to the first)
  bool closed = false;
  /// Both ends on the mesh boundary (or closed): such a line can be a seam.
  bool boundary_to_boundary = false;
  double length = 0;          ///< in the mesh's units
  double mean_angle_deg = 0;  ///< length-weighted mean dihedral angle
  double max_angle_deg = 0;
  double extension = 0;       ///< length added by extend_to_boundary (mesh units)
  /// Valley: the surface rises on both sides (face normals oriented to +z);
  /// Ridge: it falls; Mixed: both along the line.
  FeatureKind kind = FeatureKind::Mixed;
};

/// Dihedral angle (degrees, 0 = flat) of every edge; 0 on boundary edges.
std::vector<double> dihedral_angles(const TriMesh& m, const Topology& t);

/// The feature lines of m, longest first (ties by first vertex).
std::vector<FeatureLine> feature_lines(const TriMesh& m, const Topology& t, const FeatureLineOptions& options = {});

/// Carries the ends of an open line that stop inside the surface on to the
/// boundary, edge by edge, each time along the edge most nearly straight on
/// (turning less than max_turn_deg). Gives up (returns false, line
/// unchanged) when an end would turn more, come back to a vertex of the
/// line, reach a vertex with avoid[v] (#V or empty), or when the added
/// length would pass max_length (mesh units). On success the line is
/// boundary_to_boundary and its length includes the extension (the angles
/// stay those of the crease).
bool extend_to_boundary(const TriMesh& m, const Topology& t, FeatureLine& line, double max_turn_deg, double max_length,
                        const std::vector<char>& avoid = {});

/// The feature lines that can be seams: open and simple, from boundary to
/// boundary, first those that are, then (longest first) those whose ends
/// extend_to_boundary carries on to it without meeting a line taken before.
std::vector<FeatureLine> crease_seams(const TriMesh& m, const Topology& t, const FeatureLineOptions& options = {});

}  // namespace velum
