#pragma once
// Seeded terrain: 2-D gradient noise, its fractional-Brownian sum and the heightfield grid.

#include <array>
#include <cstddef>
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

// One step of the generator behind Webots' wbrandom.js, x -> (1140671485 x + 12820163) mod 2^24,
// evaluated as JavaScript does it: in doubles, so the product is rounded to 53 bits before
// the sum and the modulo. (Exact integer arithmetic gives another sequence, and another
// terrain, from the second draw on.)
std::uint32_t webots_lcg_next(std::uint32_t state);

// The noise of Webots' UnevenTerrain.proto (R2023b): a permutation of 1..256 drawn with
// webots_lcg_next, 256 gradient directions 2 pi k / 256, and the sum of four quintic
// "surflets" around (x, y). Defined for x, y >= 0, where Webots samples it.
class WebotsPerlin {
 public:
  explicit WebotsPerlin(std::uint32_t seed);
  // Entry i mod 256 of the permutation (Webots repeats it once; indices of up to 512 occur).
  int permutation(std::size_t i) const { return perm_[i & 1023U]; }
  double noise(double x, double y, long long period) const;
  // sum_o 0.5^o noise(2^o x, 2^o y, 128 2^o) for o = 0 .. octaves-1.
  double fbm(double x, double y, int octaves) const;

 private:
  double surflet(double x, double y, long long gx, long long gy, long long period) const;

  std::array<std::uint16_t, 1024> perm_{};
  std::array<std::array<double, 2>, 256> directions_{};
};

// The grid of a TerrainSpec of kind webots_uneven, as Webots builds its ElevationGrid:
// height = height_scale_m (1 + fbm(i / nx, j / ny)) / 2 for the noise's indices i, j, the
// grid's point (ix, iy) holding list entry ix + nx iy of a list written with i falling from
// nx - 1 and j rising (so for a square grid ix = j, iy = nx - 1 - i), spaced size / (n - 1)
// and centred on translation_m.
HeightfieldGrid make_webots_uneven_heightfield(const TerrainSpec& spec);

// The bilinear interpolation of the grid's samples (HeightfieldGrid::height_at follows ODE's
// two triangles a cell instead); clamped to the edge outside.
double bilinear_height_at(const HeightfieldGrid& grid, double x_m, double y_m);

}  // namespace wheg::engine
