#pragma once
// Where anchors may go: the candidate vertices on the patch sides, the mast
// candidates at the peaks, the ground vertices.
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/layout/layout.hpp"
#include "velum/membrane/membrane.hpp"

namespace velum {

/// Anchor candidates of a layout: patch corners (layout.corner_vertex and
/// every Patch::corners) plus vertices spaced about anchor_spacing apart along
/// every patch side (maximal chains of seam and mesh-boundary edges between
/// corners or junctions; a closed chain without corner starts at its smallest
/// vertex id). Sorted vertex ids. Uses options.anchor_spacing only.
std::vector<int> anchor_candidates(const TriMesh& mesh, const Topology& topo, const Layout& layout,
                                   const MembraneOptions& options = {});

/// Mast candidates: the interior vertices that are the highest (z) within
/// `radius` (Euclidean, fraction of the bbox diagonal) and stand at least
/// `prominence` (fraction of the diagonal) above the mean height of the
/// vertices between radius/2 and radius from them, highest first; at most
/// max_count of them (< 0: all). Vertices within radius/2 of the mesh
/// boundary are not candidates (an anchor there is a boundary anchor).
std::vector<int> mast_candidates(const TriMesh& mesh, const Topology& topo, double radius = 0.1,
                                 double prominence = 0.01, int max_count = -1);

/// Ground vertices for options.ground (sorted ids; empty for None or a closed mesh).
std::vector<int> ground_vertices(const TriMesh& mesh, const Topology& topo, const MembraneOptions& options = {});

}  // namespace velum
