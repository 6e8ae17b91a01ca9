#pragma once
// Small 2D polygon helpers of the fabrication stage. A polygon is a closed
// loop of points, first != last; counter-clockwise means positive area.
// Boolean operations and offsets go through Clipper (in the .cpp files only).
#include <vector>

#include "velum/core/mesh.hpp"

namespace velum {

/// Signed area (positive when counter-clockwise).
double polygon_area(const std::vector<Vec2>& polygon);
/// Length of the closed boundary.
double polygon_perimeter(const std::vector<Vec2>& polygon);
/// Area centroid (the vertex mean for a degenerate polygon).
Vec2 polygon_centroid(const std::vector<Vec2>& polygon);
/// Bounding box: min corner, max corner.
void polygon_bounds(const std::vector<Vec2>& polygon, Vec2& lo, Vec2& hi);
/// Even-odd point in polygon test.
bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon);
/// Distance from p to the boundary.
double distance_to_boundary(const Vec2& p, const std::vector<Vec2>& polygon);
/// The stretch [x0, x1] of the line y = p.y inside the polygon (even-odd)
/// that holds p; false when p is not inside.
bool horizontal_chord(const std::vector<Vec2>& polygon, const Vec2& p, double& x0, double& x1);
/// Convex hull, counter-clockwise, starting at the lowest-x (then lowest-y)
/// point, without collinear points (Andrew's monotone chain).
std::vector<Vec2> convex_hull(std::vector<Vec2> points);
/// Pole of inaccessibility: the interior point farthest from the boundary (to
/// `precision`, quadtree search), and that distance. Falls back to the
/// centroid for a degenerate polygon.
Vec2 pole_of_inaccessibility(const std::vector<Vec2>& polygon, double precision, double* distance = nullptr);

}  // namespace velum
