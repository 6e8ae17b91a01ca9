#include <gtest/gtest.h>

#include <clipper.hpp>

#include <cmath>
#include <numbers>

#include "fabricate/layout_check.hpp"
#include "fabricate/pieces.hpp"
#include "velum/core/errors.hpp"
#include "velum/fabricate/nesting.hpp"
#include "velum/fabricate/patterns.hpp"

using namespace velum;

namespace {

using test::expect_valid_layout;

std::vector<std::vector<Vec2>> placed_cuts(const PatternsResult& r) {
  std::vector<std::vector<Vec2>> out;
  for (const Pattern& p : r.patterns) out.push_back(p.cut);
  return out;
}

}  // namespace

TEST(Nesting, PatternsDoNotOverlapAndStayOnTheRoll) {
  for (const test::TestPieces& tp : {test::grid_quadrants(), test::dome_pieces(), test::grid_l_shape()}) {
    PatternOptions o;
    o.scale = 0.3;
    const PatternsResult r = make_patterns(tp.pieces, o);
    EXPECT_EQ(r.nesting_method, "libnest2d") << r.nesting_message;
    EXPECT_FALSE(r.nesting_fallback) << r.nesting_message;
    expect_valid_layout(placed_cuts(r), r.roll_width_mm, o.nesting.spacing_mm, r.roll_length_mm);
    EXPECT_GT(r.utilization, 0.0);
    EXPECT_LE(r.utilization, 1.0);
    // Warp stays along the roll: rotations 0 or 180 degrees only.
    for (const Pattern& p : r.patterns)
      EXPECT_NEAR(std::abs(std::remainder(p.roll_rotation, std::numbers::pi)), 0.0, 1e-12) << "P" << p.id;
  }
}

TEST(Nesting, ManyPartsWithFreeRotation) {
  // 12 quadrants of three grids (different sizes), free rotation in 45 degree steps.
  std::vector<PatternPiece> pieces;
  int id = 0, seam = 0;
  for (double size : {1.0, 1.6, 2.2}) {
    test::TestPieces tp = test::grid_quadrants(6, 6, size, size);
    int max_seam = 0;
    for (PatternPiece& p : tp.pieces) {
      p.id = id++;
      for (int& s : p.edge_seam)
        if (s >= 0) {
          max_seam = std::max(max_seam, s);
          s += seam;
        }
      for (int& g : p.boundary_global) g += 1000 * seam;
      pieces.push_back(p);
    }
    seam += max_seam + 1;
  }
  PatternOptions o;
  o.scale = 1.0;
  o.nesting.free_rotation = true;
  o.nesting.spacing_mm = 8;
  const PatternsResult r = make_patterns(pieces, o);
  EXPECT_EQ(r.nesting_method, "libnest2d") << r.nesting_message;
  expect_valid_layout(placed_cuts(r), r.roll_width_mm, 8, r.roll_length_mm);
  // Squares pack well: better than a third of the roll used.
  EXPECT_GT(r.utilization, 0.33);
}

TEST(Nesting, ShelfPackerIsValidToo) {
  const test::TestPieces tp = test::dome_pieces();
  PatternOptions o;
  o.scale = 0.3;
  o.nesting.use_libnest2d = false;
  const PatternsResult r = make_patterns(tp.pieces, o);
  EXPECT_EQ(r.nesting_method, "shelf");
  EXPECT_FALSE(r.nesting_fallback);
  expect_valid_layout(placed_cuts(r), r.roll_width_mm, o.nesting.spacing_mm, r.roll_length_mm);
  // libnest2d does at least as well as the shelf packer here.
  o.nesting.use_libnest2d = true;
  const PatternsResult n = make_patterns(tp.pieces, o);
  EXPECT_LE(n.roll_length_mm, r.roll_length_mm * 1.0001);
}

TEST(Nesting, RawOutlinesAndBadInput) {
  // Triangles and rectangles straight into nest_on_roll.
  std::vector<std::vector<Vec2>> parts;
  for (int k = 0; k < 7; ++k) {
    const double s = 200 + 60 * k;
    if (k % 2) parts.push_back({{0, 0}, {s, 0}, {0.5 * s, 0.8 * s}});
    else parts.push_back({{0, 0}, {s, 0}, {s, 0.5 * s}, {0, 0.5 * s}});
  }
  NestOptions o;
  o.roll_width_mm = 900;
  o.spacing_mm = 10;
  const NestResult r = nest_on_roll(parts, o);
  ASSERT_EQ(r.placements.size(), parts.size());
  std::vector<std::vector<Vec2>> placed;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    placed.emplace_back();
    for (const Vec2& p : parts[i]) placed.back().push_back(r.placements[i].apply(p));
  }
  expect_valid_layout(placed, o.roll_width_mm, o.spacing_mm, r.roll_length_mm);
  EXPECT_THROW(nest_on_roll({{{0, 0}, {2000, 0}, {2000, 2000}, {0, 2000}}}, o), InvalidInputError);
  EXPECT_THROW(nest_on_roll({{{0, 0}, {1, 1}}}, o), InvalidInputError);
  o.roll_width_mm = -1;
  EXPECT_THROW(nest_on_roll(parts, o), InvalidInputError);
  EXPECT_TRUE(nest_on_roll({}, NestOptions{}).placements.empty());
}

// Beyond libnest2d_max_parts the shelf packer places the parts (no
// fallback: by choice), still a valid layout; at or below it libnest2d does.
TEST(Nesting, ManyPartsGoToTheShelfPacker) {
  std::vector<std::vector<Vec2>> parts;
  for (int k = 0; k < 12; ++k) {
    const double len = 3000 + 250 * k, w = 400 + 70 * (k % 5);
    parts.push_back({{0, 0}, {len, 0}, {len, w}, {0, w}});
  }
  NestOptions o;
  o.libnest2d_max_parts = 10;
  const NestResult shelf = nest_on_roll(parts, o);
  EXPECT_EQ(shelf.method, "shelf");
  EXPECT_FALSE(shelf.fallback);
  EXPECT_NE(shelf.message.find("12 parts"), std::string::npos) << shelf.message;
  o.libnest2d_max_parts = 12;
  const NestResult nest = nest_on_roll(parts, o);
  EXPECT_EQ(nest.method, "libnest2d");
  for (const NestResult* r : {&shelf, &nest}) {
    std::vector<std::vector<Vec2>> placed;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      placed.emplace_back();
      for (const Vec2& p : parts[i]) placed.back().push_back(r->placements[i].apply(p));
    }
    expect_valid_layout(placed, o.roll_width_mm, o.spacing_mm, r->roll_length_mm);
    EXPECT_GT(r->utilization, 0.5) << r->method;
  }
  o.libnest2d_max_parts = -1;
  EXPECT_THROW(nest_on_roll(parts, o), InvalidInputError);
}

TEST(Nesting, TwentyFivePartsStayInOneRollWithLibnest2d) {
  // Regression: with a weak out-of-roll penalty libnest2d opened extra bins here.
  const test::TestPieces tp = test::dome_pieces(36, 24);
  PatternOptions o;
  o.scale = 0.5;
  const PatternsResult r = make_patterns(tp.pieces, o);
  ASSERT_EQ(r.patterns.size(), 25u);
  EXPECT_EQ(r.nesting_method, "libnest2d") << r.nesting_message;
  expect_valid_layout(placed_cuts(r), r.roll_width_mm, o.nesting.spacing_mm, r.roll_length_mm);
  o.nesting.use_libnest2d = false;
  EXPECT_LT(r.roll_length_mm, make_patterns(tp.pieces, o).roll_length_mm);
}
