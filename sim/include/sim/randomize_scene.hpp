#pragma once
/// Draws one trial's scene from a scene and its randomization ranges (Scene::randomize) and
/// LED placement errors (LedSpec::placement_error). Deterministic per seed; seed 0 returns the
/// scene with its LEDs placed at their nominal positions plus any fixed offsets it gives.

#include <cstdint>

#include "sim/scene.hpp"

namespace sim {

Scene randomize_scene(const Scene& scene, std::uint64_t seed);

}  // namespace sim
