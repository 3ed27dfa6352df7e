#pragma once
/// Random vectors drawn one coordinate at a time. The arguments of one call are evaluated in an
/// order the compiler picks (gcc: the last first; clang: the first first), so
/// Eigen::Vector3d(u(rng), u(rng), u(rng)) gave a seed different data under clang (found
/// building the suite with clang for ASan). These draw in gcc's order, so every seed keeps the
/// data it had.

#include <Eigen/Core>

namespace valved_test {

template <class Dist, class Rng>
Eigen::Vector3d draw3(Dist& d, Rng& rng) {
  const double z = d(rng), y = d(rng), x = d(rng);
  return {x, y, z};
}

template <class Dist, class Rng>
Eigen::Vector2d draw2(Dist& d, Rng& rng) {
  const double y = d(rng), x = d(rng);
  return {x, y};
}

}  // namespace valved_test
