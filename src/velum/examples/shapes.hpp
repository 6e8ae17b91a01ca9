#pragma once
// Generated meshes: the built-in examples of `velum example` and the simple
// analytic shapes the tests use. All are manifold with well-shaped triangles.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "velum/core/mesh.hpp"

namespace velum {

/// Names of the built-in examples, in the order `velum example --list` shows them.
std::vector<std::string> example_names();
/// One-line description of a built-in example.
std::string example_description(std::string_view name);
/// Default resolution of a built-in example (cells along the longer side or rings).
int example_default_resolution(std::string_view name);
/// Builds a built-in example. resolution <= 0 takes the default. Throws
/// InvalidInputError for an unknown name (listing the known ones) or a
/// resolution outside [2, 1000].
TriMesh make_example(std::string_view name, int resolution = 0);

/// Flat rectangle [-w/2,w/2] x [-h/2,h/2] in z = 0, nx by ny cells, each cell
/// split along alternating diagonals.
TriMesh make_grid(int nx, int ny, double w = 1.0, double h = 1.0);
/// Flat disk of the given radius in z = 0 made of `rings` concentric rings of
/// near-equilateral triangles (6 r^2 faces).
TriMesh make_disk(int rings, double radius = 1.0);
/// Open cylinder around the z axis (two boundary circles).
TriMesh make_cylinder(int around, int along, double radius = 1.0, double length = 2.0);
/// Closed icosphere of radius 1, `subdivisions` times refined (20 * 4^s faces).
TriMesh make_sphere(int subdivisions);
/// Catenoid band x = c cosh(z/c) (cos t, sin t), z in [-h, h]: a minimal surface.
TriMesh make_catenoid(int around, int along, double c = 1.0, double h = 0.6);
/// Maps every vertex of m through fn (positions only).
TriMesh map_vertices(TriMesh m, const std::function<Vec3(const Vec3&)>& fn);

}  // namespace velum
