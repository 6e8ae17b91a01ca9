#pragma once
// The direction graph of a cross field and field-aligned path tracing on it
// (paper section 5, Figure 5; DESIGN.md "DirectionGraph and paths").
//
// Node (v,k) = direction k (0..3) of the cross field at vertex v, id 4v+k.
// Arc (v,k) -> (w,k') for every mesh edge vw whose direction, projected into
// v's tangent plane, is within 45 degrees of direction k; k' is the direction
// at w that k is matched to across the edge (CrossField::matching). A path is
// a walk along such arcs: at each vertex it carries the direction it leaves in.
#include <span>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"
#include "velum/field/cross_field.hpp"

namespace velum {

struct DirectionGraphOptions {
  /// Arc cost = edge length * (1 + angle_penalty * (angle / 45 deg)^2), angle
  /// between the projected edge and the node's direction.
  double angle_penalty = 2.0;
};

struct DirectionArc {
  int to = -1;      ///< target node 4w+k'
  int edge = -1;    ///< mesh edge vw
  double cost = 0;  ///< length x angle penalty
};

struct DirectionGraph {
  int num_vertices = 0;
  std::vector<int> offsets;         ///< 4#V+1, CSR into arcs
  std::vector<DirectionArc> arcs;
  Eigen::VectorXi matching;         ///< #E, copied from the field
  Eigen::MatrixX2i edges;           ///< #E by 2, copied from the topology

  static int node(int v, int k) { return 4 * v + (k & 3); }
  int num_nodes() const { return 4 * num_vertices; }
  std::span<const DirectionArc> out(int node) const {
    return {arcs.data() + offsets[node], arcs.data() + offsets[node + 1]};
  }
  /// The direction at the other end of edge e that direction k at `from` matches.
  int transport(int e, int from, int k) const {
    const int m = matching[e];
    return edges(e, 0) == from ? (k + m) & 3 : (k - m) & 3;
  }
};

/// Builds the graph. field must have #V frames and #E matchings (else
/// InvalidInputError naming the array).
DirectionGraph build_direction_graph(const TriMesh& m, const Topology& t, const CrossField& field,
                                     const DirectionGraphOptions& options = {});

/// A traced path: vertices in order, the direction (0..3) in which the path
/// leaves each vertex (for the last vertex of an open path, the direction of
/// arrival continued), and the mesh edges between consecutive vertices (for a
/// closed loop the last edge goes back to vertices[0]). No vertex repeats.
struct TracedPath {
  std::vector<int> vertices, directions, edges;
  bool closed = false;
  double cost = 0;        ///< sum of arc costs
  int seed_vertex = -1;   ///< where it was traced from
  int seed_direction = -1;
  int num_vertices() const { return static_cast<int>(vertices.size()); }
};

enum class TraceStatus {
  ok,
  seed_blocked,      ///< the seed's node (or its opposite) is blocked by an inserted path
  seed_on_boundary,  ///< seeds must be interior vertices
  no_path,           ///< neither both ways to the boundary nor a closed loop exists
};
const char* to_string(TraceStatus s);

/// What an inserted path forbids to later ones. Either vector may be empty (= nothing blocked).
struct TraceConstraints {
  std::vector<char> blocked_node;  ///< 4#V: nodes a path may not visit
  std::vector<char> blocked_edge;  ///< #E: edges a path may not use
  /// #V (or empty): vertices where a path ends as it does at the boundary
  /// (the feature lines, PathSystem::insert_features); no seed on them.
  std::vector<char> end_vertex;
};

struct TraceOptions {
  /// A closed loop through the seed is taken when its cost <= loop_bias x the
  /// cost of the open path (both ways to the boundary), or when there is no open path.
  double loop_bias = 1.0;
  bool allow_loops = true;
};

struct TraceResult {
  TraceStatus status = TraceStatus::no_path;
  TracedPath path;  ///< empty unless status == ok
  bool ok() const { return status == TraceStatus::ok; }
};

/// Traces the path through seed vertex s in direction k: the shortest path in
/// the graph from (s,k) to the mesh boundary, then from (s,k+2) to the
/// boundary avoiding the first half's vertices, or a shortest closed loop back
/// into (s,k). The search never uses two nodes of one vertex, so paths are
/// simple. Paths end at the first boundary vertex they reach.
TraceResult trace_path(const DirectionGraph& g, const Topology& t, int s, int k,
                       const TraceConstraints& constraints = {}, const TraceOptions& options = {});

/// The cheapest walk from vertex a to vertex b that follows the field: along
/// the graph's arcs (field-aligned, cost as they are), turning from one
/// direction to the next at a vertex for turn_cost (a length). Returns its
/// vertices from a to b (a vertex may repeat when the walk crosses itself),
/// empty when b cannot be reached. Edges with blocked_edge[e] (#E or empty)
/// are not used.
std::vector<int> field_walk(const DirectionGraph& g, int a, int b, double turn_cost,
                            const std::vector<char>& blocked_edge = {});

/// Multi-source graph distance that stays within matching direction layers:
/// node (v,k) is joined to (w, transport(e,v,k)) for every edge e = vw, with
/// the edge length as cost (no angle restriction). sources are node ids.
/// Returns 4#V distances (infinity where unreachable). edge_length is #E.
std::vector<double> layer_distance(const DirectionGraph& g, const Topology& t, const Eigen::VectorXd& edge_length,
                                   const std::vector<int>& sources);

}  // namespace velum
