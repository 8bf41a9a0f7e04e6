// SPDX-License-Identifier: Apache-2.0
#pragma once
// One random stream per noise source of a simulated run (each range sensor,
// the wheel slip, the camera shake), seeded from (run seed, source, index):
// adding a sensor or drawing more of one source does not re-order the noise
// any other source sees. (All simulated sonars drawing from one generator
// moved a single run's % in band by up to 14 points when two sensors were
// added.)
#include <cstddef>
#include <cstdint>
#include <random>

namespace followd::hal::sim {

enum class NoiseSource : std::uint32_t { kRange = 1, kWheelSlip = 2, kCameraShake = 3 };

[[nodiscard]] inline std::mt19937 noise_stream(std::int64_t seed, NoiseSource source, std::size_t index = 0) {
  const auto s = static_cast<std::uint64_t>(seed);
  std::seed_seq seq{static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(s >> 32),
                    static_cast<std::uint32_t>(source), static_cast<std::uint32_t>(index)};
  return std::mt19937(seq);
}

}  // namespace followd::hal::sim
