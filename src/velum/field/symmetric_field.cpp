#include "velum/field/symmetric_field.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

namespace {
constexpr double kQuarter = kPi / 2;

/// Angle of tangent vector d in the frame of vertex v.
double angle_at(const CrossField& field, int v, const Vec3& d) {
  return std::atan2(d.dot(field.e2.row(v).transpose()), d.dot(field.e1.row(v).transpose()));
}

void check_group(const SymmetryGroup& group, int nv, const char* who) {
  for (const auto& g : group.elements)
    if (static_cast<int>(g.vertex.size()) != nv)
      throw InvalidInputError(std::string(who) + ": the symmetry maps have " + std::to_string(g.vertex.size()) +
                              " vertices, the mesh " + std::to_string(nv));
}
}  // namespace

void symmetrize_field(CrossField& field, const TriMesh& m, const Topology& t, const SymmetryGroup& group) {
  if (group.empty()) return;
  const int nv = m.num_vertices();
  check_group(group, nv, "symmetrize_field");
  Eigen::VectorXd theta = field.theta;
  for (int v = 0; v < nv; ++v) {
    std::complex<double> z = std::polar(1.0, 4.0 * field.theta[v]);
    // g maps g(v) to v (every element is an involution): the image of the
    // cross at g(v) is a cross at v.
    for (const auto& g : group.elements)
      z += std::polar(1.0, 4.0 * angle_at(field, v, g.apply_direction(field.direction(g.vertex[v], 0))));
    if (std::abs(z) > 1e-6 * group.order()) theta[v] = std::arg(z) / 4.0;
  }
  field.theta = theta;
  field_matchings(field, t);
  field_singularities(field, m, t);
}

std::vector<int> mirror_directions(const CrossField& field, const SymmetryElement& g) {
  const int nv = static_cast<int>(field.theta.size());
  check_group(SymmetryGroup{{}, {g}}, nv, "mirror_directions");
  std::vector<int> table(4 * static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    const int w = g.vertex[v];
    for (int k = 0; k < 4; ++k) {
      const double phi = angle_at(field, w, g.apply_direction(field.direction(v, k))) - field.theta[w];
      const long r = std::lround(phi / kQuarter);
      table[4 * v + k] = static_cast<int>(((r % 4) + 4) % 4);
    }
  }
  return table;
}

}  // namespace velum
