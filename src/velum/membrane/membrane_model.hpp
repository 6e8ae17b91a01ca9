#pragma once
// The membrane model of paper section 4.1, eq. 1 (DESIGN.md "Membrane"):
// every non-anchor vertex is the weighted average of its one-ring,
//   v_i = sum_j w_ij v_j / sum_j w_ij,
// with fixed positive cotangent weights taken from the target. Written as
// per-vertex equations (K x)_i = 0 with K the weighted graph Laplacian
// (K_ii = sum_j w_ij, K_ij = -w_ij), which is also the stiffness matrix of a
// force-density net with densities w_ij: the membrane is the minimizer of
// sum_edges w_ij |v_i - v_j|^2 / 2 for given anchor positions.
//
// Boundary model (MembraneModelOptions::edges). With EdgeModel::Free (the
// paper's model) a boundary vertex is the average of its neighbours like any
// other, so a free edge is pulled inward between anchors. With
// EdgeModel::Cable every mesh-boundary edge carries a cable in a sleeve (a
// seam between patches is welded, not an edge: only topological boundary
// edges get one): a cable of tension T pulls its two end vertices with force
// density T / len_e (force density method), against the membrane's
// cotangent-weighted pull p w_ij (p the isotropic prestress). Divided by p,
// the cable adds the dimensionless weight
//   c_e = (T / p) / len_e      (len_e: target length of boundary edge e)
// to K, so K stays a symmetric weighted Laplacian with positive weights and
// every solver built on it (equilibrium, MembraneSolver, the bound search) and
// equilibrium_residual take the cables into account unchanged. T / p is a
// length (the radius of the circular arc a cable takes between two anchors
// in a uniform isotropic prestress field): the effect depends on the ratio
// of that length to the spans, not on the mesh resolution (measured: a
// 10 m square held at its corners sags 0.941 / 0.942 m at 16 / 32 cells with
// T/p = 10 m; with free edges 3.93 / 4.09 m, still growing with resolution).
#include <Eigen/SparseCore>
#include <vector>

#include "velum/core/mesh.hpp"
#include "velum/core/topology.hpp"

namespace velum {

/// How the mesh-boundary vertices are held between anchors.
enum class EdgeModel {
  Free,   ///< paper's model: a boundary vertex is the average of its neighbours
  Cable,  ///< an edge cable of tension cable_tension runs along every boundary loop
};

/// How one boundary loop is held (MembraneModelOptions::loops).
enum class LoopSupport {
  Default,  ///< as MembraneModelOptions::edges
  Free,     ///< a free edge (no cable), whatever edges says
  Cable,    ///< an edge cable, whatever edges says
  Fixed,    ///< a rigid edge (beam, arch, wall, mast ring): every vertex held at its target, no cable
};

/// A cable along a seam (a ridge or valley cable, issue 20): a chain of
/// mesh edges, each with the force density (tension / p) / len_e like an edge
/// cable. It lets the membrane hold a crease: where the cable bends, its pull
/// balances the membrane's pull across the fold.
struct SeamCable {
  std::vector<int> vertices;  ///< in order, consecutive ones joined by an edge; >= 2
  bool closed = false;        ///< the last vertex joins the first
  double tension = 0;         ///< T / p, a length in the mesh's units (as cable_tension), >= 0
};

struct MembraneModelOptions {
  /// Cotangent weights below this fraction of the local mean |weight| are
  /// raised to it. Per edge ab the local mean is min(mean_a, mean_b), mean_v
  /// being the mean |w| over the edges at v; the weights stay symmetric, so K
  /// stays symmetric positive semi-definite. (Cable weights are not clamped,
  /// and do not enter the local means.)
  double min_weight_fraction = 0.05;
  /// Boundary model.
  EdgeModel edges = EdgeModel::Free;
  /// EdgeModel::Cable: the cable tension divided by the membrane prestress,
  /// T / p, a LENGTH in the units of the mesh the model is built on (e.g. a
  /// 20 kN cable in a 2 kN/m membrane, mesh in metres: 10; on a copy scaled
  /// to bbox diagonal 1, divide by the original diagonal). >= 0; 0 is the
  /// same as EdgeModel::Free. Ignored for EdgeModel::Free.
  double cable_tension = 0.0;
  /// Per boundary loop (index in Topology::boundary_loops) how it is held;
  /// empty or shorter than the loops = Default for the rest. Fixed loops are
  /// held by MembraneSolver (every vertex an anchor of kind Edge); the model
  /// itself only leaves them without a cable.
  std::vector<LoopSupport> loops = {};
  /// Cables along seams (interior edge chains; any edge, also a boundary one,
  /// adds to whatever else it carries).
  std::vector<SeamCable> seam_cables = {};
};

/// The support of boundary loop `loop` with Default resolved to Free / Cable
/// by options.edges (Cable with cable_tension 0 stays Cable: it has no force).
LoopSupport loop_support(const MembraneModelOptions& options, int loop);
/// The vertices of the Fixed loops, sorted.
std::vector<int> fixed_loop_vertices(const Topology& topo, const MembraneModelOptions& options);

/// Throws InvalidInputError (naming `who`) when an option is out of range.
void check_model_options(const MembraneModelOptions& options, const char* who);

/// The linear per-vertex equations of the membrane.
struct MembraneModel {
  Eigen::VectorXd edge_weight;      ///< #E positive (clamped) membrane weights w_e (cotangent)
  Eigen::VectorXd cable_weight;     ///< #E cable weights c_e = (T/p) / len_e on cable loop and seam cable edges, else 0
  Eigen::SparseMatrix<double> K;    ///< #V by #V weighted Laplacian, (K x)_i = sum_j (w_ij + c_ij) (x_i - x_j)
  int num_clamped = 0;              ///< edges whose cotangent weight was raised
  int num_cable_edges = 0;          ///< edges with c_e > 0
};

/// Builds the membrane equations from the target's cotangent weights, plus
/// the cable weights of the edges of the loops whose loop_support is Cable
/// and of the seam cables (target lengths). Throws InvalidInputError when an
/// option is out of range, a seam cable's vertices are not joined by edges, or
/// a cable edge has zero length.
MembraneModel build_membrane_model(const TriMesh& target, const Topology& topo,
                                   const MembraneModelOptions& options = {});

/// The seam cable tension T / p (>= 0) that best balances the membrane at the
/// cable's inner vertices on the target: the least-squares T of
/// sum_i |f_i + T g_i|^2, f_i the force of `model` at vertex i (without this
/// cable) and g_i the pull of a unit tension cable, sum over the cable's
/// edges at i of (t_j - t_i) / len_e. 0 when the cable is straight or bends
/// the wrong way (it cannot push).
double fit_seam_cable_tension(const MembraneModel& model, const TriMesh& target, const SeamCable& cable);

/// Net force of the membrane and the edge cables at vertex v:
/// sum_j (w_ij + c_ij) (x_j - x_i) = -(K x)_v, in the units of V (force per
/// unit of prestress). V is #V by 3.
Vec3 membrane_force(const MembraneModel& model, const Eigen::MatrixX3d& V, int v);

/// max over vertices with is_anchor[v] == 0 of |v_i - sum_j k_ij v_j / sum_j k_ij|
/// (k_ij = w_ij + c_ij: membrane and cable forces) divided by
/// mean_edge_length (dimensionless). V is #V by 3, is_anchor #V.
double equilibrium_residual(const MembraneModel& model, const Eigen::MatrixX3d& V,
                            const std::vector<char>& is_anchor, double mean_edge_length);

struct EquilibriumResult {
  Eigen::MatrixX3d positions;       ///< #V by 3, in the target's units
  std::vector<Vec3> anchor_forces;  ///< per anchor (same order as the input), net membrane + cable force
  double max_deviation = 0;         ///< max |v_i - t_i| / bbox diagonal
  double mean_deviation = 0;        ///< mean |v_i - t_i| / bbox diagonal
  double residual = 0;              ///< equilibrium_residual of the positions
};

/// Equilibrium for a given anchor set (paper eq. 1-2): the positions that
/// minimize sum_i |v_i - t_i|^2 with eq. 1 exact at every non-anchor vertex;
/// anchors with fixed[k] != 0 stay at their target (or at their row of
/// `held`, #V by 3 in the target's units, when it is given), the others are
/// free unknowns. anchors: vertex ids (no duplicates); fixed: one flag per
/// anchor (empty = all free). Solved through the dual: x = t - K_MF^T lambda,
/// (K_MF K_MF^T) lambda = K_M t (M = membrane rows, F = non-fixed columns),
/// one sparse SPD solve of size #M plus one refinement step.
/// Throws InvalidInputError for out-of-range or duplicate anchors, or when a
/// connected set of membrane vertices touches no anchor (its position would
/// be undetermined).
EquilibriumResult equilibrium(const TriMesh& target, const Topology& topo, const std::vector<int>& anchors,
                              const std::vector<char>& fixed = {}, const MembraneModelOptions& options = {},
                              const Eigen::MatrixX3d& held = {});

}  // namespace velum
