#pragma once
// Seeded terrain: 2-D gradient noise, its fractional-Brownian sum and the heightfield grid.

#include <array>
#include <cstdint>

#include <wheg/engine/geometry.hpp>
#include <wheg/engine/scene.hpp>

namespace wheg::engine {

// Perlin's improved gradient noise in 2-D with a permutation drawn from `seed`; zero at
// integer lattice points, values within about [-1, 1].
class GradientNoise {
 public:
  explicit GradientNoise(std::uint64_t seed);
  double at(double x, double y) const;

 private:
  std::array<std::uint8_t, 512> perm_{};
};

// sum_o 0.5^o noise(2^o x, 2^o y) for o = 0 .. octaves-1 (as Webots' UnevenTerrain).
double fbm(const GradientNoise& noise, double x, double y, int octaves);

// The grid of a TerrainSpec of kind fbm: noise coordinates are x / feature_x and
// y / feature_y, heights are scaled to [0, height_m] peak to valley.
HeightfieldGrid make_fbm_heightfield(const TerrainSpec& spec);

}  // namespace wheg::engine
