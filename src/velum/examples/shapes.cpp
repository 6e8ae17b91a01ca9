#include "velum/examples/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "velum/core/errors.hpp"
#include "velum/core/geometry.hpp"

namespace velum {

namespace {


struct Builder {
  std::vector<Vec3> V;
  std::vector<Eigen::Vector3i> F;
  int add(const Vec3& p) {
    V.push_back(p);
    return static_cast<int>(V.size()) - 1;
  }
  void tri(int a, int b, int c) { F.emplace_back(a, b, c); }
  TriMesh mesh() const {
    TriMesh m;
    m.V.resize(static_cast<int>(V.size()), 3);
    m.F.resize(static_cast<int>(F.size()), 3);
    for (size_t i = 0; i < V.size(); ++i) m.V.row(i) = V[i].transpose();
    for (size_t i = 0; i < F.size(); ++i) m.F.row(i) = F[i].transpose();
    return m;
  }
};

// Grid of (nx+1) x (ny+1) vertices over the unit square [0,1]^2 mapped through
// fn(u, v); cells split along alternating diagonals. Optionally periodic in u.
TriMesh param_grid(int nx, int ny, const std::function<Vec3(double, double)>& fn, bool periodic_u = false) {
  Builder b;
  const int cols = periodic_u ? nx : nx + 1;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i < cols; ++i) b.add(fn(double(i) / nx, double(j) / ny));
  auto id = [&](int i, int j) { return j * cols + (periodic_u ? i % nx : i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = id(i, j), c = id(i + 1, j), d = id(i + 1, j + 1), e = id(i, j + 1);
      if ((i + j) % 2 == 0) {
        b.tri(a, c, d);
        b.tri(a, d, e);
      } else {
        b.tri(a, c, e);
        b.tri(c, d, e);
      }
    }
  return b.mesh();
}

// Concentric-ring disk over the unit disk mapped through fn(x, y).
TriMesh ring_disk(int rings, const std::function<Vec3(double, double)>& fn) {
  Builder b;
  std::vector<std::vector<int>> ring(rings + 1);
  std::vector<std::vector<double>> angle(rings + 1);
  ring[0].push_back(b.add(fn(0, 0)));
  angle[0].push_back(0);
  for (int k = 1; k <= rings; ++k) {
    const int n = 6 * k;
    const double r = double(k) / rings;
    const double offset = (k % 2) * kPi / n;  // stagger rings
    for (int i = 0; i < n; ++i) {
      const double t = offset + 2 * kPi * i / n;
      ring[k].push_back(b.add(fn(r * std::cos(t), r * std::sin(t))));
      angle[k].push_back(t);
    }
  }
  for (int i = 0; i < 6; ++i) b.tri(ring[0][0], ring[1][i], ring[1][(i + 1) % 6]);
  for (int k = 1; k < rings; ++k) {
    // Merge the two rings by angle; each step makes one triangle.
    const auto& in = ring[k];
    const auto& out = ring[k + 1];
    const int ni = static_cast<int>(in.size()), no = static_cast<int>(out.size());
    int i = 0, o = 0;
    auto ang = [&](const std::vector<double>& a, int idx, int n) { return a[idx % n] + 2 * kPi * (idx / n); };
    // Start both at their first vertex; unwrap angles relative to ring k's first.
    double base = angle[k][0];
    auto ai = [&](int idx) { return ang(angle[k], idx, ni) - base; };
    auto ao = [&](int idx) {
      double a = ang(angle[k + 1], idx, no) - base;
      return a;
    };
    while (i < ni || o < no) {
      const bool advance_out = (i >= ni) || (o < no && ao(o + 1) < ai(i + 1));
      if (advance_out) {
        b.tri(in[i % ni], out[o % no], out[(o + 1) % no]);
        ++o;
      } else {
        b.tri(in[i % ni], out[o % no], in[(i + 1) % ni]);
        ++i;
      }
    }
  }
  return b.mesh();
}

struct ExampleInfo {
  const char* name;
  const char* description;
  int resolution;
};

constexpr ExampleInfo kExamples[] = {
    {"hypar", "hyperbolic paraboloid z = xy/2 over a 10 x 10 square (the classic saddle)", 32},
    {"sail4", "four-point sail: two high and two low corners, edges curved inward", 32},
    {"cone", "tent with a raised centre ring: a log-profile cone over an annulus", 16},
    {"mast_tent", "four-point conical tent on a mast: a scalloped rim, low at the corners, around a small head ring", 16},
    {"two_peak", "tent with two peaks over a 12 x 7 rectangle (a mast under each: velum design --masts auto)", 32},
    {"dome", "spherical cap over a disk (synclastic: needs interior anchors)", 20},
    {"vault", "barrel vault: a half cylinder over a rectangle (developable)", 32},
    {"wave", "corrugated canopy: three waves across a rectangle", 40},
    {"canopy", "free-form canopy: a saddle with a lifted corner over a rounded plan", 36},
};

}  // namespace

std::vector<std::string> example_names() {
  std::vector<std::string> names;
  for (const auto& e : kExamples) names.emplace_back(e.name);
  return names;
}

std::string example_description(std::string_view name) {
  for (const auto& e : kExamples)
    if (name == e.name) return e.description;
  return {};
}

int example_default_resolution(std::string_view name) {
  for (const auto& e : kExamples)
    if (name == e.name) return e.resolution;
  return 0;
}

TriMesh make_example(std::string_view name, int resolution) {
  const int def = example_default_resolution(name);
  if (def == 0) {
    std::string known;
    for (const auto& e : kExamples) known += std::string(known.empty() ? "" : ", ") + e.name;
    throw InvalidInputError("make_example: unknown example '" + std::string(name) + "' (known: " + known + ")");
  }
  const int n = resolution <= 0 ? def : resolution;
  if (n < 2 || n > 1000)
    throw InvalidInputError("make_example: resolution " + std::to_string(n) + " is outside [2, 1000]");

  if (name == "hypar") {
    return param_grid(n, n, [](double u, double v) {
      const double x = 10 * (u - 0.5), y = 10 * (v - 0.5);
      return Vec3(x, y, x * y / 10.0);
    });
  }
  if (name == "sail4") {
    // Square plan whose edges bow inward by 12% of the side; corners alternate
    // high and low (z = 1.6 xy over the unit square scaled to 8 m).
    return param_grid(n, n, [](double u, double v) {
      const double s = 2 * u - 1, t = 2 * v - 1;
      const double bow = 0.12;
      const double x = s * (1 - bow * (1 - t * t)), y = t * (1 - bow * (1 - s * s));
      return Vec3(4 * x, 4 * y, 2.4 * x * y + 2.6);
    });
  }
  if (name == "cone") {
    // Annulus r in [r0, R] with geometric ring spacing (square cells), height
    // h ln(r/R)/ln(r0/R): the centre ring is high, the rim on the ground.
    const double r0 = 0.15, R = 1.0, h = 0.55;
    const int along = n;
    const int around = std::max(8, static_cast<int>(std::lround(2 * kPi * along / std::log(R / r0))));
    return param_grid(around, along, [=](double u, double v) {
      const double r = R * std::pow(r0 / R, v);
      const double t = 2 * kPi * u;
      return Vec3(5 * r * std::cos(t), 5 * r * std::sin(t), 5 * h * std::log(r / R) / std::log(r0 / R));
    }, true);
  }
  if (name == "mast_tent") {
    // A four-point conical tent: a head ring of 0.4 m radius 2 m up (8% of
    // the diagonal: `--boundary auto` holds it as a mast ring), a rim low at
    // four corners (0.3 m) and higher between them (0.6 m), its plan bowed
    // inward between the corners by 12% as an edge cable pulls it. Rings
    // spaced geometrically (r = r_rim^(1-v) r0^v, square cells) with height
    // linear in v: the log profile of a cone. Shallow on purpose: an
    // isotropic membrane (the model of membrane_model.hpp) cannot span a
    // small ring far above its rim (a catenoid of these radii rises at most
    // ~1.5 m); steeper cones need anisotropic prestress.
    const double R = 5.0, r0 = 0.4, H = 2.0, bow = 0.12, z_low = 0.3, z_high = 0.6;
    const int along = n;
    const int around = std::max(8, 4 * static_cast<int>(std::lround(2 * kPi * along / std::log(R / r0) / 4)));
    return param_grid(around, along, [=](double u, double v) {
      const double t = 2 * kPi * u, s2 = std::pow(std::sin(2 * t), 2);
      const double r_rim = R * (1 - bow * s2), z_rim = z_low + (z_high - z_low) * s2;
      const double r = r_rim * std::pow(r0 / r_rim, v);
      return Vec3(r * std::cos(t), r * std::sin(t), z_rim + (H - z_rim) * v);
    }, true);
  }
  if (name == "two_peak") {
    // Two point-supported peaks at (+-3, 0): the height is a sum of two
    // logarithms, the profile an isotropic membrane takes around a point
    // support (harmonic away from the peaks, rounded within 0.3 m of them),
    // over a 12 x 7 rectangle; 0.3 m at the lowest corner, peaks ~2.4 m.
    const double a = 0.7, rc = 0.3, W = 12.0, D = 7.0;
    auto height = [=](double x, double y) {
      double z = 0;
      for (const double px : {-W / 4, W / 4}) z += a * std::log(W / std::sqrt((x - px) * (x - px) + y * y + rc * rc));
      return z;
    };
    const double z_corner = height(W / 2, D / 2);
    const int ny = std::max(2, static_cast<int>(std::lround(n * D / W)));
    return param_grid(n, ny, [=](double u, double v) {
      const double x = W * (u - 0.5), y = D * (v - 0.5);
      return Vec3(x, y, height(x, y) - z_corner + 0.3);
    });
  }
  if (name == "dome") {
    // Spherical cap of radius 6 over a disk of radius 4 (rise ~1.53).
    const double Rs = 6.0, a = 4.0;
    const double z0 = std::sqrt(Rs * Rs - a * a);
    return ring_disk(n, [=](double x, double y) {
      const double px = a * x, py = a * y;
      return Vec3(px, py, std::sqrt(std::max(0.0, Rs * Rs - px * px - py * py)) - z0);
    });
  }
  if (name == "vault") {
    // Half cylinder of radius 3, 8 long; cells roughly square.
    const int around = n, along = std::max(2, static_cast<int>(std::lround(n * 8.0 / (kPi * 3.0))));
    return param_grid(around, along, [](double u, double v) {
      const double t = kPi * u;
      return Vec3(3 * std::cos(t), 8 * (v - 0.5), 3 * std::sin(t));
    });
  }
  if (name == "wave") {
    const int ny = std::max(2, n * 6 / 10);
    return param_grid(n, ny, [](double u, double v) {
      const double x = 10 * (u - 0.5), y = 6 * (v - 0.5);
      return Vec3(x, y, 2.2 + 0.5 * std::sin(3 * kPi * u) * (1 - 0.35 * std::cos(2 * kPi * v)) + 0.8 * (v - 0.5));
    });
  }
  // canopy: rounded-square plan (superellipse), a saddle with one lifted corner.
  return ring_disk(n / 2 > 2 ? n / 2 : 3, [](double x, double y) {
    const double r = std::hypot(x, y);
    double px = x, py = y;
    if (r > 0) {
      // Push the disk outwards towards a superellipse |x|^4 + |y|^4 = 1.
      const double c = std::abs(x / r), s = std::abs(y / r);
      const double k = 1.0 / std::pow(std::pow(c, 4) + std::pow(s, 4), 0.25);
      px *= k;
      py *= k;
    }
    const double X = 5 * px, Y = 4 * py;
    const double z = 2.0 + 0.09 * (X * X - Y * Y) + 0.6 * std::exp(-((X - 3) * (X - 3) + (Y - 2.5) * (Y - 2.5)) / 6.0);
    return Vec3(X, Y, z);
  });
}

TriMesh make_grid(int nx, int ny, double w, double h) {
  return param_grid(nx, ny, [=](double u, double v) { return Vec3(w * (u - 0.5), h * (v - 0.5), 0.0); });
}

TriMesh make_disk(int rings, double radius) {
  return ring_disk(rings, [=](double x, double y) { return Vec3(radius * x, radius * y, 0.0); });
}

TriMesh make_cylinder(int around, int along, double radius, double length) {
  return param_grid(around, along, [=](double u, double v) {
    const double t = 2 * kPi * u;
    return Vec3(radius * std::cos(t), radius * std::sin(t), length * (v - 0.5));
  }, true);
}

TriMesh make_catenoid(int around, int along, double c, double h) {
  return param_grid(around, along, [=](double u, double v) {
    const double t = 2 * kPi * u, z = h * (2 * v - 1);
    const double r = c * std::cosh(z / c);
    return Vec3(r * std::cos(t), r * std::sin(t), z);
  }, true);
}

TriMesh make_sphere(int subdivisions) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  Builder b;
  const double P[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                           {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (auto& p : P) b.add(Vec3(p[0], p[1], p[2]).normalized());
  const int T[20][3] = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& t : T) b.tri(t[0], t[1], t[2]);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int i, int j) {
      auto key = std::minmax(i, j);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const int id = b.add((b.V[i] + b.V[j]).normalized());
      mid.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> faces;
    faces.swap(b.F);
    for (const auto& f : faces) {
      const int a = midpoint(f[0], f[1]), c = midpoint(f[1], f[2]), d = midpoint(f[2], f[0]);
      b.tri(f[0], a, d);
      b.tri(f[1], c, a);
      b.tri(f[2], d, c);
      b.tri(a, c, d);
    }
  }
  return b.mesh();
}

TriMesh map_vertices(TriMesh m, const std::function<Vec3(const Vec3&)>& fn) {
  for (int v = 0; v < m.num_vertices(); ++v) m.V.row(v) = fn(m.vertex(v)).transpose();
  return m;
}

}  // namespace velum
