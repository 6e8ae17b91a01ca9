#pragma once
// The small design the run/ tests share: sail4 at resolution 10, delta 3%.
#include "velum/examples/shapes.hpp"
#include "velum/run/checked_design.hpp"

namespace velum::test {

inline CheckedDesignOptions sail_options() {
  CheckedDesignOptions o;
  o.params.delta_max = 0.03;
  o.input.path = "example:sail4";
  o.version = "test";
  return o;
}

inline const TriMesh& sail() {
  static const TriMesh m = make_example("sail4", 10);
  return m;
}

}  // namespace velum::test
