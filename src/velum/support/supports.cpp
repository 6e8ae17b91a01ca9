// Poles, ropes and ground anchors (paper section 6.1, eq. 6).
//
// How: clearance intervals by sampling heights and testing the trimmed rope
// segment against the membrane's AABB tree; per anchor, the rope options are
// (pole, sampled height) pairs; the exact l0 optimum over the options is found
// by trying every subset of at most 3 ropes with closed-form least squares and
// keeping only strictly positive tensions (a subset whose least-squares
// tensions are not all positive has its NNLS optimum on a smaller subset,
// which is tried on its own). Poles are added greedily, scored with one NNLS
// over all options per anchor (the same optimum residual, by Caratheodory).
#include "velum/support/supports.hpp"
#include "velum/core/geometry.hpp"

#include <numbers>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/LU>
#include <Eigen/QR>

#include "velum/core/errors.hpp"
#include "velum/core/parallel.hpp"
#include "velum/core/timing.hpp"
#include "velum/core/topology.hpp"
#include "velum/mesh/distance.hpp"

namespace velum {

const char* support_kind_name(SupportKind k) {
  switch (k) {
    case SupportKind::Rope: return "rope";
    case SupportKind::Ground: return "ground";
    case SupportKind::Pillar: return "pillar";
    case SupportKind::Edge: return "edge";
    case SupportKind::Mast: return "mast";
  }
  return "?";
}

std::vector<HeightInterval> rope_height_intervals(const DistanceQuery& membrane, const Vec3& anchor,
                                                  const Vec2& foot_xy, double ground_z, double max_height,
                                                  int samples, double trim) {
  std::vector<HeightInterval> out;
  int run_start = -1;
  double run_low = 0, prev_h = 0;
  for (int k = 1; k <= samples; ++k) {
    const double h = max_height * k / samples;
    const Vec3 end(foot_xy.x(), foot_xy.y(), ground_z + h);
    const Vec3 d = end - anchor;
    const double len = d.norm();
    bool clear = false;
    if (len > 2 * trim) clear = !membrane.segment_intersects(anchor + d * (trim / len), end);
    if (clear && run_start < 0) {
      run_start = k;
      run_low = h;
    }
    if (!clear && run_start >= 0) {
      out.push_back({run_low, prev_h});
      run_start = -1;
    }
    prev_h = h;
  }
  if (run_start >= 0) out.push_back({run_low, prev_h});
  return out;
}

double pole_clear_height(const DistanceQuery& membrane, const Vec2& foot_xy, double ground_z, double max_height,
                         const Vec3* own_vertex, double trim) {
  const Vec3 origin(foot_xy.x(), foot_xy.y(), ground_z), up(0, 0, 1);
  double t_min = 0;
  // Each skipped hit lies within trim of own_vertex, and t_min moves on by
  // at least trim / 4 per step: a bounded number of steps.
  for (int step = 0; step < 64; ++step) {
    const std::optional<RayHit> hit = membrane.first_ray_hit(origin, up, t_min);
    if (!hit || hit->t >= max_height) return max_height;
    if (own_vertex && (hit->point - *own_vertex).norm() <= trim) {
      t_min = hit->t + 0.25 * trim;
      continue;
    }
    return std::clamp(hit->t - trim, 0.0, max_height);
  }
  return std::clamp(t_min, 0.0, max_height);
}

double nnls3(const Eigen::Matrix3Xd& A, const Vec3& b, Eigen::VectorXd& x) {
  const int n = static_cast<int>(A.cols());
  x = Eigen::VectorXd::Zero(n);
  if (n == 0) return b.norm();
  std::vector<char> passive(n, 0);
  const double tol = 1e-12 * std::max(1.0, b.norm()) * std::max(1.0, A.cwiseAbs().maxCoeff());
  auto solve_passive = [&](Eigen::VectorXd& z) {
    std::vector<int> idx;
    for (int j = 0; j < n; ++j)
      if (passive[j]) idx.push_back(j);
    z = Eigen::VectorXd::Zero(n);
    if (idx.empty()) return;
    Eigen::Matrix3Xd Ap(3, idx.size());
    for (size_t k = 0; k < idx.size(); ++k) Ap.col(k) = A.col(idx[k]);
    const Eigen::VectorXd zp = Ap.colPivHouseholderQr().solve(b);
    for (size_t k = 0; k < idx.size(); ++k) z[idx[k]] = zp[k];
  };
  for (int outer = 0; outer < 3 * n + 10; ++outer) {
    const Eigen::VectorXd w = A.transpose() * (b - A * x);
    int best = -1;
    double wmax = tol;
    for (int j = 0; j < n; ++j)
      if (!passive[j] && w[j] > wmax) {
        wmax = w[j];
        best = j;
      }
    if (best < 0) break;
    passive[best] = 1;
    Eigen::VectorXd z;
    for (int inner = 0; inner < 3 * n + 10; ++inner) {
      solve_passive(z);
      bool positive = true;
      for (int j = 0; j < n; ++j)
        if (passive[j] && z[j] <= 0) positive = false;
      if (positive) break;
      double alpha = std::numeric_limits<double>::infinity();
      for (int j = 0; j < n; ++j)
        if (passive[j] && z[j] <= 0) alpha = std::min(alpha, x[j] / (x[j] - z[j]));
      x += alpha * (z - x);
      for (int j = 0; j < n; ++j)
        if (passive[j] && x[j] <= tol) {
          passive[j] = 0;
          x[j] = 0;
        }
    }
    for (int j = 0; j < n; ++j) x[j] = passive[j] ? std::max(0.0, z[j]) : 0.0;
  }
  return (A * x - b).norm();
}

namespace {

struct PoleSpec {
  int vertex = -1;
  Vec2 xy = Vec2::Zero();
  bool centre = false;
  double cap = 0;  ///< highest attachment (pole_clear_height, or the height cap for the centre pole)
};

struct RopeOption {
  int pole = -1;
  double height = 0;
  HeightInterval interval;
  Vec3 dir = Vec3::Zero();
  Vec3 end = Vec3::Zero();
};

/// The best rope set of one anchor over its options.
struct SubsetChoice {
  std::vector<int> options;      ///< chosen option indices
  std::vector<double> tensions;  ///< in units of |f| (unit required force)
  double ratio = 1;              ///< |residual| / |f|
  double objective = 0;
  bool feasible = false;
  double best_ratio = 1;         ///< min ratio over all subsets
  std::vector<int> best_options;
  std::vector<double> best_tensions;
};

/// Every subset of at most max_ropes options: least squares, strictly
/// positive tensions only. g is the unit reaction -f/|f|; the objective is
/// ratio^2 * weight + lambda * k, subject to ratio <= thr.
SubsetChoice exhaustive(const std::vector<RopeOption>& opts, const Vec3& g, double weight, double lambda,
                        double thr, int max_ropes) {
  SubsetChoice c;
  const int n = static_cast<int>(opts.size());
  const double eps = 1e-12;
  // Ties (within 1e-12, e.g. the many exact 3-rope fits) go to the smaller
  // total tension: a geometric rule, so symmetric inputs get symmetric ropes.
  double best_tsum = 0, tsum_chosen = 0;
  auto consider = [&](const std::vector<int>& idx, const std::vector<double>& t, double ratio) {
    const double obj = ratio * ratio * weight + lambda * static_cast<double>(idx.size());
    double tsum = 0;
    for (double x : t) tsum += x;
    const double tol = 1e-12;
    if (ratio < c.best_ratio - tol || (ratio <= c.best_ratio + tol && tsum < best_tsum - tol)) {
      c.best_ratio = ratio;
      c.best_options = idx;
      c.best_tensions = t;
      best_tsum = tsum;
    }
    if (ratio <= thr + tol &&
        (!c.feasible || obj < c.objective - tol || (obj <= c.objective + tol && tsum < tsum_chosen - tol))) {
      c.feasible = true;
      c.objective = obj;
      c.ratio = ratio;
      c.options = idx;
      c.tensions = t;
      tsum_chosen = tsum;
    }
  };
  c.best_ratio = 2;  // replaced by the empty set below
  consider({}, {}, 1.0);
  for (int a = 0; a < n && max_ropes >= 1; ++a) {
    const Vec3& da = opts[a].dir;
    const double ta = da.dot(g);
    if (ta > eps) consider({a}, {ta}, (g - ta * da).norm());
    for (int b = a + 1; b < n && max_ropes >= 2; ++b) {
      const Vec3& db = opts[b].dir;
      const double cab = da.dot(db), gb = db.dot(g);
      const double det = 1 - cab * cab;
      if (det > 1e-10) {
        const double t0 = (ta - cab * gb) / det, t1 = (gb - cab * ta) / det;
        if (t0 > eps && t1 > eps) consider({a, b}, {t0, t1}, (g - t0 * da - t1 * db).norm());
      }
      for (int e = b + 1; e < n && max_ropes >= 3; ++e) {
        Eigen::Matrix3d D;
        D << da, db, opts[e].dir;
        const double det3 = D.determinant();
        if (std::abs(det3) < 1e-9) continue;
        const Vec3 t = D.inverse() * g;
        if (t.minCoeff() > eps) consider({a, b, e}, {t[0], t[1], t[2]}, (g - D * t).norm());
      }
    }
  }
  return c;
}

/// Smallest residual ratio any rope set reaches (NNLS over all options when 3 ropes are allowed).
double best_ratio(const std::vector<RopeOption>& opts, const Vec3& g, int max_ropes) {
  if (max_ropes >= 3) {
    Eigen::Matrix3Xd A(3, opts.size());
    for (size_t k = 0; k < opts.size(); ++k) A.col(k) = opts[k].dir;
    Eigen::VectorXd x;
    return std::min(1.0, nnls3(A, g, x));
  }
  return exhaustive(opts, g, 0, 0, -1, max_ropes).best_ratio;
}

/// Keeps the max_options options best aligned with g (stable: ties keep their order).
void prune(std::vector<RopeOption>& opts, const Vec3& g, int max_options) {
  if (static_cast<int>(opts.size()) <= max_options) return;
  std::vector<int> order(opts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return opts[a].dir.dot(g) > opts[b].dir.dot(g); });
  order.resize(max_options);
  std::sort(order.begin(), order.end());
  std::vector<RopeOption> kept;
  for (int k : order) kept.push_back(opts[k]);
  opts = std::move(kept);
}

/// Boundary vertices spread evenly by arc length over the loops (at most m).
std::vector<int> pole_candidates(const TriMesh& m, const Topology& topo, int max_candidates) {
  std::vector<int> verts;
  std::vector<double> arc;
  double total = 0;
  for (const auto& loop : topo.boundary_loops) {
    for (size_t k = 0; k < loop.size(); ++k) {
      verts.push_back(loop[k]);
      arc.push_back(total);
      total += (m.vertex(loop[(k + 1) % loop.size()]) - m.vertex(loop[k])).norm();
    }
  }
  if (static_cast<int>(verts.size()) <= max_candidates) return verts;
  std::vector<int> out;
  size_t j = 0;
  for (int k = 0; k < max_candidates; ++k) {
    const double target = (k + 0.5) * total / max_candidates;
    while (j + 1 < arc.size() && std::abs(arc[j + 1] - target) <= std::abs(arc[j] - target)) ++j;
    if (out.empty() || out.back() != verts[j]) out.push_back(verts[j]);
  }
  return out;
}

}  // namespace

void validate(const SupportOptions& o) {
  const char* fn = "design_supports: ";
  auto bad = [&](const std::string& what) { throw InvalidInputError(fn + what); };
  if (!(o.prestress > 0) || !std::isfinite(o.prestress)) bad("prestress must be > 0");
  if (o.max_poles < 0) bad("max_poles must be >= 0");
  if (!(o.residual >= 0)) bad("residual must be >= 0");
  if (!(o.lambda >= 0)) bad("lambda must be >= 0");
  if (o.height_samples < 1 || o.height_samples > 10000) bad("height_samples must be in [1, 10000]");
  if (o.heights_per_interval < 1) bad("heights_per_interval must be >= 1");
  if (o.max_ropes < 1 || o.max_ropes > 3) bad("max_ropes must be 1, 2 or 3");
  if (o.max_candidates < 0) bad("max_candidates must be >= 0");
  if (o.max_options < 1) bad("max_options must be >= 1");
  if (!(o.trim >= 0) || !(o.ground_tolerance >= 0)) bad("trim and ground_tolerance must be >= 0");
  if (!(o.max_height_factor > 0)) bad("max_height_factor must be > 0");
  if (!std::isfinite(o.max_height)) bad("max_height must be finite");
}

namespace {

// The supports of one membrane, designed step by step (design_supports).
struct SupportDesign {
  const TriMesh& membrane;
  const std::vector<Anchor>& anchors;
  const SupportOptions& o;
  const int nv = membrane.num_vertices();
  const int na = static_cast<int>(anchors.size());
  const bool symmetric = o.symmetry && !o.symmetry->empty();
  Topology topo;
  SupportResult res;
  double diag = 0, ground = 0, trim = 0, thr = 0;
  std::vector<char> needs = std::vector<char>(na, 0);         // per anchor: needs ropes
  std::vector<Vec3> g = std::vector<Vec3>(na, Vec3::Zero());  // unit reactions -f/|f|
  std::vector<double> weight = std::vector<double>(na, 0);    // (|f| / s)^2
  std::vector<int> need_list;                                 // the anchors that need ropes
  const DistanceQuery query{membrane};
  std::vector<PoleSpec> poles;
  int boundary_poles = 0, first_greedy_pole = 0;
  std::vector<int> cand_all;  // candidate pole vertices (with their mirror images)
  int ncand = 0;
  std::vector<int> cand_index;  // per vertex: its index in cand_all, or -1
  // options[i]: all rope options of anchor i on the current poles (before pruning)
  std::vector<std::vector<RopeOption>> options = std::vector<std::vector<RopeOption>>(na);
  // Options of (anchor, candidate pole) pairs, computed once (pole index set on use).
  std::vector<std::vector<RopeOption>> cache;
  std::vector<char> cached;
  std::atomic<long> cache_tests{0};
  std::vector<double> ratio;  // per anchor: the best residual ratio on the current poles
  std::vector<SubsetChoice> choice;
  std::vector<std::vector<RopeOption>> final_opts;
  // Symmetry: anchor i is the image of the lower-numbered anchor image_of[i].first
  // under element image_of[i].second; it gets that anchor's ropes, mirrored.
  std::vector<std::pair<int, int>> image_of;
  std::vector<int> pole_at;  // per vertex: the pole there, or -1

  SupportDesign(const TriMesh& membrane, const std::vector<Anchor>& anchors, const SupportOptions& o)
      : membrane(membrane), anchors(anchors), o(o) {
    if (membrane.num_faces() == 0) bad("the membrane has no faces");
    for (size_t i = 0; i < anchors.size(); ++i)
      if (anchors[i].vertex < 0 || anchors[i].vertex >= nv)
        bad("anchor " + std::to_string(i) + " has vertex " + std::to_string(anchors[i].vertex) + " outside [0, " +
            std::to_string(nv) + ")");
    topo = build_topology(membrane);
    std::vector<char> on_boundary(nv, 0);
    for (const auto& loop : topo.boundary_loops)
      for (int v : loop) on_boundary[v] = 1;
    for (int v : o.poles)
      if (v < 0 || v >= nv || !on_boundary[v]) bad("pole vertex " + std::to_string(v) + " is not a boundary vertex");
    if (symmetric)
      for (const auto& el : o.symmetry->elements)
        if (static_cast<int>(el.vertex.size()) != nv) bad("the symmetry maps do not fit the membrane");
    const Vec3 lo = membrane.V.colwise().minCoeff(), hi = membrane.V.colwise().maxCoeff();
    diag = (hi - lo).norm();
    ground = std::numeric_limits<double>::infinity();
    for (const auto& loop : topo.boundary_loops)
      for (int v : loop) ground = std::min(ground, membrane.V(v, 2));
    if (!std::isfinite(ground)) ground = lo.z();
    res.ground_z = ground;
    res.max_height = o.max_height > 0 ? o.max_height : o.max_height_factor * std::max(hi.z() - ground, 0.1 * diag);
    trim = o.trim * diag;
    thr = o.residual;
  }

  [[noreturn]] void bad(const std::string& what) const { throw InvalidInputError("design_supports: " + what); }

  // Forces, and which anchors need ropes.
  void classify_anchors() {
    res.anchors.resize(na);
    double fmax = 0;
    for (const auto& a : anchors) fmax = std::max(fmax, o.prestress * a.force.norm());
    double fsum = 0;
    int nneed = 0;
    for (int i = 0; i < na; ++i) {
      AnchorSupport& s = res.anchors[i];
      s.vertex = anchors[i].vertex;
      s.position = anchors[i].position;
      s.force = o.prestress * anchors[i].force;
      const bool on_ground = anchors[i].kind == AnchorKind::Fixed ||
                             std::abs(s.position.z() - ground) <= o.ground_tolerance * diag;
      if (anchors[i].kind == AnchorKind::Edge || anchors[i].kind == AnchorKind::Mast) {
        s.kind = anchors[i].kind == AnchorKind::Edge ? SupportKind::Edge : SupportKind::Mast;
      } else if (on_ground) {
        s.kind = SupportKind::Ground;
        s.on_ground = true;
        s.ground_force = -s.force;
      } else if (s.force.norm() > 1e-12 * fmax) {
        needs[i] = 1;
        fsum += s.force.norm();
        ++nneed;
      }
    }
    res.force_scale = nneed > 0 ? fsum / nneed : 0;
    for (int i = 0; i < na; ++i) {
      if (!needs[i]) continue;
      const double fn_i = res.anchors[i].force.norm();
      g[i] = -res.anchors[i].force / fn_i;
      const double s = o.scale == ForceScale::MeanForce ? res.force_scale : fn_i;
      weight[i] = (fn_i / s) * (fn_i / s);
    }
    for (int i = 0; i < na; ++i)
      if (needs[i]) need_list.push_back(i);
  }

  // A pole at boundary vertex v: its ropes attach no higher than it clears the membrane.
  PoleSpec boundary_pole(int v) const {
    const Vec3 at = membrane.V.row(v).transpose();
    const Vec2 xy = at.head<2>();
    return PoleSpec{v, xy, false, pole_clear_height(query, xy, ground, res.max_height, &at, trim)};
  }

  // The images of v under the group, v first (just v without symmetry).
  std::vector<int> orbit_of(int v) const {
    std::vector<int> orbit{v};
    if (symmetric)
      for (const auto& el : o.symmetry->elements)
        if (std::find(orbit.begin(), orbit.end(), el.vertex[v]) == orbit.end()) orbit.push_back(el.vertex[v]);
    return orbit;
  }

  // The centre pole and the given ones, then the candidates for more and
  // the rope options on the poles so far.
  void place_given_poles() {
    if (o.centre_pole) {
      Vec2 c = Vec2::Zero();
      int cnt = 0;
      for (int i = 0; i < na; ++i)
        if (needs[i]) {
          c += res.anchors[i].position.head<2>();
          ++cnt;
        }
      if (cnt == 0)
        for (int i = 0; i < na; ++i) {
          c += res.anchors[i].position.head<2>();
          ++cnt;
        }
      if (cnt > 0) c /= cnt;
      poles.push_back({-1, c, true, res.max_height});
    }
    for (int v : o.poles) {
      bool dup = false;
      for (const auto& p : poles) dup = dup || p.vertex == v;
      if (dup) continue;
      poles.push_back(boundary_pole(v));
      ++boundary_poles;
    }
    if (boundary_poles > o.max_poles) bad("more given poles than max_poles");
    first_greedy_pole = static_cast<int>(poles.size());
    if (symmetric)
      for (const auto& el : o.symmetry->elements)
        if (static_cast<int>(el.vertex.size()) != nv) bad("the symmetry maps do not fit the membrane");
    cand_all = pole_candidates(membrane, topo, o.max_candidates);
    if (symmetric) {
      const size_t given = cand_all.size();
      for (size_t k = 0; k < given; ++k)
        for (const int w : orbit_of(cand_all[k]))
          if (std::find(cand_all.begin(), cand_all.end(), w) == cand_all.end()) cand_all.push_back(w);
    }
    res.num_candidates = static_cast<int>(cand_all.size());
    ncand = static_cast<int>(cand_all.size());
    cand_index.assign(nv, -1);
    for (int c = 0; c < ncand; ++c) cand_index[cand_all[c]] = c;
    cache.resize(static_cast<size_t>(na) * ncand);
    cached.assign(static_cast<size_t>(na) * ncand, 0);
    for (int p = 0; p < static_cast<int>(poles.size()); ++p) add_pole_options(p, need_list);
    ratio.assign(na, 0);
    for (int i : need_list) ratio[i] = best_ratio(pruned(options[i], i), g[i], o.max_ropes);
  }

  std::vector<RopeOption> pair_options(int i, const PoleSpec& p, int pole_index) const {
    const std::vector<HeightInterval> ivs = rope_height_intervals(
        query, res.anchors[i].position, p.xy, ground, res.max_height, o.height_samples, trim);
    std::vector<RopeOption> out;
    const double step = res.max_height / o.height_samples;
    const int k_cap = static_cast<int>(std::floor(p.cap / step + 1e-9));
    for (const auto& iv : ivs) {
      const int ka = static_cast<int>(std::lround(iv.low / step));
      const int kb = std::min(static_cast<int>(std::lround(iv.high / step)), k_cap);
      if (kb < ka) continue;
      const int m = kb - ka + 1, H = o.heights_per_interval;
      std::vector<int> ks;
      if (m <= H) {
        for (int k = ka; k <= kb; ++k) ks.push_back(k);
      } else if (H == 1) {
        ks.push_back(ka + (m - 1) / 2);
      } else {
        for (int j = 0; j < H; ++j) {
          const int k = ka + static_cast<int>(std::lround(double(j) * (m - 1) / (H - 1)));
          if (ks.empty() || ks.back() != k) ks.push_back(k);
        }
      }
      for (int k : ks) {
        RopeOption r;
        r.pole = pole_index;
        r.height = res.max_height * k / o.height_samples;
        r.interval = {iv.low, res.max_height * kb / o.height_samples};
        r.end = Vec3(p.xy.x(), p.xy.y(), ground + r.height);
        r.dir = (r.end - res.anchors[i].position).normalized();
        out.push_back(r);
      }
    }
    return out;
  }

  std::vector<RopeOption> candidate_options(int i, int v) {
    const int c = cand_index[v];
    const PoleSpec p = boundary_pole(v);
    if (c < 0) {  // a given pole outside the candidate sample
      cache_tests += o.height_samples;
      return pair_options(i, p, -1);
    }
    const size_t slot = static_cast<size_t>(i) * ncand + c;
    if (!cached[slot]) {
      cache[slot] = pair_options(i, p, -1);
      cached[slot] = 1;
      cache_tests += o.height_samples;
    }
    return cache[slot];
  }

  void add_pole_options(int pole_index, const std::vector<int>& which) {
    std::vector<std::vector<RopeOption>> extra(which.size());
    const PoleSpec& p = poles[pole_index];
    parallel_for(static_cast<int>(which.size()), o.threads, [&](int k) {
      if (p.centre) {
        extra[k] = pair_options(which[k], p, pole_index);
        cache_tests += o.height_samples;
      } else {
        extra[k] = candidate_options(which[k], p.vertex);
      }
      for (auto& op : extra[k]) op.pole = pole_index;
    });
    for (size_t k = 0; k < which.size(); ++k)
      options[which[k]].insert(options[which[k]].end(), extra[k].begin(), extra[k].end());
  }

  std::vector<RopeOption> pruned(std::vector<RopeOption> v, int i) const {
    prune(v, g[i], o.max_options);
    return v;
  }

  // Greedy pole addition: the candidate (with its mirror images) that leaves
  // the fewest anchors failing, then the lowest sum of their ratios.
  void add_greedy_poles() {
    while (boundary_poles < o.max_poles) {
      std::vector<int> failing;
      double cur_sum = 0;
      for (int i : need_list)
        if (ratio[i] > thr + 1e-12) {
          failing.push_back(i);
          cur_sum += ratio[i];
        }
      if (failing.empty()) break;
      std::vector<int> cands;
      for (int v : cand_all) {
        bool used = false;
        for (const auto& p : poles) used = used || p.vertex == v;
        // With symmetry a candidate brings its images: the orbit must fit.
        if (!used && boundary_poles + static_cast<int>(orbit_of(v).size()) <= o.max_poles) cands.push_back(v);
      }
      if (cands.empty()) break;
      // new ratios of every failing anchor with each candidate pole (and its images) added
      const int nc = static_cast<int>(cands.size()), nf = static_cast<int>(failing.size());
      std::vector<double> new_ratio(static_cast<size_t>(nc) * nf);
      // Fill the cache first, one job per (anchor, candidate) slot, so that the
      // loop below only reads it: mirror images make jobs share slots, and two
      // threads filling one slot is a data race.
      std::vector<std::pair<int, int>> fill;  // (anchor, pole vertex)
      std::vector<char> queued(cached.size(), 0);
      for (int c = 0; c < nc; ++c)
        for (const int v : orbit_of(cands[c])) {
          if (cand_index[v] < 0) continue;  // not cached (a given pole)
          for (const int i : failing) {
            const size_t slot = static_cast<size_t>(i) * ncand + cand_index[v];
            if (!cached[slot] && !queued[slot]) {
              queued[slot] = 1;
              fill.emplace_back(i, v);
            }
          }
        }
      parallel_for(static_cast<int>(fill.size()), o.threads,
                   [&](int j) { candidate_options(fill[j].first, fill[j].second); });
      parallel_for(nc * nf, o.threads, [&](int job) {
        const int c = job / nf, i = failing[job % nf];
        std::vector<RopeOption> opts = options[i];
        for (const int v : orbit_of(cands[c])) {
          const std::vector<RopeOption> more = candidate_options(i, v);
          opts.insert(opts.end(), more.begin(), more.end());
        }
        new_ratio[job] = best_ratio(pruned(std::move(opts), i), g[i], o.max_ropes);
      });
      int best = -1, best_count = nf;
      double best_sum = cur_sum;  // a pole must lower the sum by more than 1e-9
      for (int c = 0; c < nc; ++c) {
        int count = 0;
        double sum = 0;
        for (int k = 0; k < nf; ++k) {
          const double r = new_ratio[static_cast<size_t>(c) * nf + k];
          sum += r;
          count += r > thr + 1e-12;
        }
        // ties (sums within 1e-9, e.g. several candidates that balance everything) keep the earlier candidate
        if (count < best_count || (count == best_count && sum < best_sum - 1e-9)) {
          best = c;
          best_count = count;
          best_sum = sum;
        }
      }
      if (best < 0) break;  // no candidate helps
      for (const int v : orbit_of(cands[best])) {
        poles.push_back(boundary_pole(v));
        ++boundary_poles;
        add_pole_options(static_cast<int>(poles.size()) - 1, need_list);
      }
      for (int i : need_list) ratio[i] = best_ratio(pruned(options[i], i), g[i], o.max_ropes);
    }
  }

  // The exact per-anchor choice of ropes (eq. 6) on the final poles.
  void choose_ropes() {
    choice.resize(na);
    final_opts.resize(na);
    parallel_for(static_cast<int>(need_list.size()), o.threads, [&](int k) {
      const int i = need_list[k];
      final_opts[i] = pruned(options[i], i);
      choice[i] = exhaustive(final_opts[i], g[i], weight[i], o.lambda, thr, o.max_ropes);
    });
  }

  void attach(int i, const std::vector<SupportRope>& ropes) {
    AnchorSupport& s = res.anchors[i];
    const double fn_i = s.force.norm();
    for (const SupportRope& r : ropes) {
      s.rope_force += r.tension * r.direction;
      s.ropes.push_back(static_cast<int>(res.ropes.size()));
      res.ropes.push_back(r);
    }
    s.residual = s.rope_force + s.force;
    s.residual_ratio = s.residual.norm() / fn_i;
    s.objective = s.residual.squaredNorm() / (fn_i * fn_i) * weight[i] + o.lambda * s.ropes.size();
    res.objective += s.objective;
    res.total_residual += s.residual.norm();
    res.max_residual_ratio = std::max(res.max_residual_ratio, s.residual_ratio);
    ++res.num_rope_anchors;
  }

  void mirrored(int i) {
    const auto [r, e] = image_of[i];
    const SymmetryElement& el = o.symmetry->elements[e];
    AnchorSupport& s = res.anchors[i];
    const AnchorSupport& from = res.anchors[r];
    s.kind = from.kind;
    s.best_residual_ratio = from.best_residual_ratio;
    const double fn_i = s.force.norm();
    res.total_best_residual += fn_i * s.best_residual_ratio;
    if (from.kind != SupportKind::Rope) {
      s.residual = el.apply_direction(from.residual) + (s.force - el.apply_direction(from.force));
      s.residual_ratio = fn_i > 0 ? s.residual.norm() / fn_i : 0;
      s.ground_force = -s.force;
      if (s.kind == SupportKind::Pillar) ++res.num_pillars;
      else ++res.num_ground;
      return;
    }
    std::vector<SupportRope> ropes;
    for (const int k : from.ropes) {
      SupportRope rope = res.ropes[k];
      const int pv = res.poles[rope.pole].vertex;
      rope.anchor = i;
      rope.pole = pv >= 0 ? pole_at[el.vertex[pv]] : rope.pole;  // the centre pole is its own image
      rope.start = s.position;
      rope.end = el.apply(rope.end);
      rope.direction = (rope.end - rope.start).normalized();
      ropes.push_back(rope);
    }
    attach(i, ropes);
  }

  // Every anchor's support: ropes, mirrored ropes, a pillar or the ground.
  void assign_supports() {
    const double cos_pillar = std::cos(o.pillar_angle_deg * kPi / 180.0);
    for (const auto& p : poles) {
      SupportPole sp;
      sp.vertex = p.vertex;
      sp.centre = p.centre;
      sp.foot = Vec3(p.xy.x(), p.xy.y(), ground);
      sp.clear_height = p.cap;
      res.poles.push_back(sp);
    }
    // Symmetry: anchor i is the image of the lower-numbered anchor image_of[i].first
    // under element image_of[i].second; it gets that anchor's ropes, mirrored.
    image_of.assign(na, {-1, -1});
    pole_at.assign(nv, -1);
    for (size_t k = 0; k < poles.size(); ++k)
      if (poles[k].vertex >= 0) pole_at[poles[k].vertex] = static_cast<int>(k);
    if (symmetric) {
      std::vector<int> anchor_at(nv, -1);
      for (int i = 0; i < na; ++i) anchor_at[res.anchors[i].vertex] = i;
      for (int i = 0; i < na; ++i)
        for (int e = 0; e < static_cast<int>(o.symmetry->elements.size()); ++e) {
          const int j = anchor_at[o.symmetry->elements[e].vertex[res.anchors[i].vertex]];
          if (j > i && image_of[j].first < 0 && needs[i] && needs[j]) image_of[j] = {i, e};
        }
    }
    for (int i = 0; i < na; ++i) {
      AnchorSupport& s = res.anchors[i];
      if (image_of[i].first >= 0) {
        mirrored(i);
        continue;
      }
      if (!needs[i]) {
        if (s.kind == SupportKind::Rope) ++res.num_rope_anchors;  // zero force
        else ++res.num_ground;
        continue;
      }
      const double fn_i = s.force.norm();
      const SubsetChoice& c = choice[i];
      s.best_residual_ratio = c.best_ratio;
      res.total_best_residual += fn_i * c.best_ratio;
      if (c.feasible) {
        s.kind = SupportKind::Rope;
        std::vector<SupportRope> mine;
        for (size_t k = 0; k < c.options.size(); ++k) {
          const RopeOption& op = final_opts[i][c.options[k]];
          SupportRope r;
          r.anchor = i;
          r.pole = op.pole;
          r.height = op.height;
          r.interval = op.interval;
          r.tension = c.tensions[k] * fn_i;
          r.direction = op.dir;
          r.start = s.position;
          r.end = op.end;
          mine.push_back(r);
        }
        // An anchor on a mirror plane is its own image: share each rope's
        // tension with its mirror rope, so the set is symmetric (the residual
        // becomes the mean of the residual and its image: no larger).
        if (symmetric)
          for (const auto& el : o.symmetry->elements) {
            if (el.vertex[s.vertex] != s.vertex || !el.reflection()) continue;
            const size_t n = mine.size();
            for (size_t k = 0; k < n; ++k) {
              const int pv = res.poles[mine[k].pole].vertex;
              const int mp = pv >= 0 ? pole_at[el.vertex[pv]] : mine[k].pole;
              if (mp < 0 || mp == mine[k].pole) continue;  // on the plane too
              auto twin = std::find_if(mine.begin(), mine.end(), [&](const SupportRope& q) {
                return q.pole == mp && std::abs(q.height - mine[k].height) <= 1e-9 * res.max_height;
              });
              if (twin == mine.end()) {
                SupportRope m = mine[k];
                m.pole = mp;
                m.end = el.apply(m.end);
                m.direction = (m.end - m.start).normalized();
                m.tension *= 0.5;
                mine[k].tension *= 0.5;
                mine.push_back(m);
              } else if (twin - mine.begin() > static_cast<long>(k)) {
                const double t = 0.5 * (mine[k].tension + twin->tension);
                mine[k].tension = twin->tension = t;
              }
            }
          }
        attach(i, mine);
      } else {
        Vec3 best_force = Vec3::Zero();
        for (size_t k = 0; k < c.best_options.size(); ++k)
          best_force += c.best_tensions[k] * fn_i * final_opts[i][c.best_options[k]].dir;
        s.residual = best_force + s.force;
        s.residual_ratio = s.residual.norm() / fn_i;
        s.ground_force = -s.force;
        const bool up = (-s.force).z() >= cos_pillar * fn_i;
        s.kind = up ? SupportKind::Pillar : SupportKind::Ground;
        if (up) ++res.num_pillars;
        else ++res.num_ground;
      }
    }
  }

  // The poles' heights and counts; the greedy poles that ended up without
  // ropes (their options lost to others) dropped.
  void finish() {
    for (const auto& r : res.ropes) {
      SupportPole& p = res.poles[r.pole];
      p.height = std::max(p.height, r.height);
      ++p.num_ropes;
      res.total_tension += r.tension;
      res.total_rope_length += r.length();
    }
    // drop the greedy poles that ended up without ropes (their options lost to others)
    std::vector<int> new_index(res.poles.size(), -1);
    std::vector<SupportPole> kept;
    for (size_t k = 0; k < res.poles.size(); ++k) {
      const bool given = res.poles[k].centre || static_cast<int>(k) < first_greedy_pole;
      if (given || res.poles[k].num_ropes > 0) {
        new_index[k] = static_cast<int>(kept.size());
        kept.push_back(res.poles[k]);
      } else {
        ++res.dropped_poles;
      }
    }
    res.poles = std::move(kept);
    for (auto& r : res.ropes) r.pole = new_index[r.pole];
    res.clearance_tests = cache_tests.load();
  }
};

}  // namespace

SupportResult design_supports(const TriMesh& membrane, const std::vector<Anchor>& anchors,
                              const SupportOptions& o) {
  const auto t0 = Clock::now();
  validate(o);
  SupportDesign d(membrane, anchors, o);
  d.classify_anchors();
  d.place_given_poles();
  d.add_greedy_poles();
  d.choose_ropes();
  d.assign_supports();
  d.finish();
  d.res.time_s = seconds_since(t0);
  return std::move(d.res);
}

}  // namespace velum
