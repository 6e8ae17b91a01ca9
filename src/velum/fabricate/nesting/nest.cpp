// The only translation unit that includes libnest2d (C++17, see nest.hpp).
// Boost.Geometry (pulled in by libnest2d) includes deprecated Boost headers.
#define BOOST_ALLOW_DEPRECATED_HEADERS
#include "velum/fabricate/nesting/nest.hpp"

#include <libnest2d/libnest2d.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

namespace velum::nesting {

bool nest_with_libnest2d(const std::vector<IPolygon>& parts, const Libnest2dOptions& options,
                         std::vector<Placement>& placements, std::string& message) {
  namespace ln = libnest2d;
  placements.assign(parts.size(), Placement{});
  message.clear();
  if (options.bin_length <= 0 || options.bin_width <= 0) {
    message = "nest_with_libnest2d: empty bin";
    return false;
  }
  try {
    std::vector<ln::Item> items;
    items.reserve(parts.size());
    for (const IPolygon& part : parts) {
      // libnest2d's Clipper backend wants clockwise, closed contours.
      ClipperLib::Path contour;
      contour.reserve(part.size() + 1);
      for (auto it = part.rbegin(); it != part.rend(); ++it)
        contour.emplace_back(static_cast<ClipperLib::cInt>(it->x), static_cast<ClipperLib::cInt>(it->y));
      if (!contour.empty()) contour.push_back(contour.front());
      items.emplace_back(contour);
    }

    using Placer = ln::NfpPlacer;
    using Selector = ln::FirstFitSelection;
    ln::NestConfig<Placer, Selector> config;
    auto& pc = config.placer_config;
    pc.rotations.clear();
    for (double r : options.rotations) pc.rotations.emplace_back(r);
    if (pc.rotations.empty()) pc.rotations.emplace_back(0.0);
    pc.alignment = Placer::Config::Alignment::BOTTOM_LEFT;
    pc.starting_point = Placer::Config::Alignment::BOTTOM_LEFT;
    pc.accuracy = static_cast<float>(options.accuracy);
    pc.parallel = false;  // deterministic and polite on a shared machine

    // Strip packing: minimize the x extent of the pile, then prefer low x and
    // low y; a large penalty keeps the part inside the roll.
    const double width = static_cast<double>(options.bin_width);
    const double length = static_cast<double>(options.bin_length);
    auto pile_box = std::make_shared<ln::Box>();
    auto pile_empty = std::make_shared<bool>(true);
    pc.before_packing = [pile_box, pile_empty](const ln::nfp::Shapes<ln::PolygonImpl>& merged,
                                               const Placer::Config::ItemGroup&,
                                               const Placer::Config::ItemGroup&) {
      *pile_empty = merged.empty();
      if (!merged.empty()) *pile_box = ln::shapelike::boundingBox(merged);
    };
    pc.object_function = [pile_box, pile_empty, width, length](const ln::Item& item) {
      const ln::Box ibb = item.boundingBox();
      const double imaxx = static_cast<double>(ibb.maxCorner().X);
      const double iminx = static_cast<double>(ibb.minCorner().X);
      const double iminy = static_cast<double>(ibb.minCorner().Y);
      const double imaxy = static_cast<double>(ibb.maxCorner().Y);
      double maxx = imaxx;
      if (!*pile_empty) maxx = std::max(maxx, static_cast<double>(pile_box->maxCorner().X));
      double score = (maxx + 0.2 * iminx + 0.05 * iminy) / width;
      const double miss = std::max(0.0, imaxy - width) + std::max(0.0, -iminy) +
                          std::max(0.0, -iminx) + std::max(0.0, imaxx - length);
      // libnest2d checks only the best candidate of each no-fit polygon, so an
      // infeasible position must score worse than any feasible one (scores of
      // feasible ones stay below 3 * length / width).
      if (miss > 0) score += 1e3 * (1.0 + length / width) * (1.0 + miss / width);
      return score;
    };

    const ln::Box bin(ln::Point{0, 0}, ln::Point{static_cast<ClipperLib::cInt>(options.bin_length),
                                                  static_cast<ClipperLib::cInt>(options.bin_width)});
    ln::nest<Placer, Selector>(items, bin, 0, config);

    for (std::size_t i = 0; i < items.size(); ++i) {
      const ln::Item& item = items[i];
      Placement& p = placements[i];
      p.rotation = static_cast<double>(item.rotation());
      p.dx = static_cast<long long>(item.translation().X);
      p.dy = static_cast<long long>(item.translation().Y);
      p.bin = item.binId();
    }
    return true;
  } catch (const std::exception& e) {
    message = std::string("libnest2d: ") + e.what();
    return false;
  }
}

}  // namespace velum::nesting
