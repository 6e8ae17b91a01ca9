#pragma once
// A cross field that respects the mirror symmetry of its mesh (paper Fig. 12):
// the image of the cross at v under every group element is the cross at the
// image vertex. The field solve on an exactly symmetric mesh is symmetric up
// to round-off where curvature aligns it, but the smoothest-field fallback
// (isotropic regions) has a free global rotation; symmetrize_field removes
// both.
#include <vector>

#include "velum/core/symmetry.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/cross_field.hpp"

namespace velum {

/// Replaces theta by the mean, in the fourth-power representation, of the
/// images of the crosses of each vertex's orbit, then recomputes the
/// matchings and singularities. The frames (e1, e2, normal) stay; a vertex
/// whose images cancel (|mean| < 1e-6) keeps its angle. No-op for an empty
/// group. Throws InvalidInputError when the group's maps do not fit m.
void symmetrize_field(CrossField& field, const TriMesh& m, const Topology& t, const SymmetryGroup& group);

/// For element g: table[4 v + k] is the direction at g.vertex[v] nearest to
/// the image g(direction(v, k)) of direction k at v (#V x 4 entries in 0..3).
std::vector<int> mirror_directions(const CrossField& field, const SymmetryElement& g);

}  // namespace velum
