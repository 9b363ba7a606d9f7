#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include <wheg/engine/terrain.hpp>

namespace wheg::engine {
namespace {

double fade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

double lerp(double a, double b, double t) {
  return a + t * (b - a);
}

// One of eight unit-ish gradient directions, dotted with the offset (x, y).
double grad(std::uint8_t hash, double x, double y) {
  switch (hash & 7U) {
    case 0:
      return x + y;
    case 1:
      return x - y;
    case 2:
      return -x + y;
    case 3:
      return -x - y;
    case 4:
      return x;
    case 5:
      return -x;
    case 6:
      return y;
    default:
      return -y;
  }
}

// cos and sin of 2 pi k / 256 from Taylor series on the first quadrant and the quarter-turn
// symmetries: only + - * /, so the directions have the same bits with every C library
// (std::cos may differ in the last bit).
std::array<double, 2> webots_direction(int k) {
  const double angle = 2.0 * std::numbers::pi * (k % 64) / 256.0;  // in [0, pi/2)
  double cos_sum = 0.0;
  double sin_sum = 0.0;
  double term = 1.0;  // angle^n / n!
  for (int n = 0; n < 40; ++n) {
    if (n % 4 == 0) cos_sum += term;
    if (n % 4 == 1) sin_sum += term;
    if (n % 4 == 2) cos_sum -= term;
    if (n % 4 == 3) sin_sum -= term;
    term *= angle / (n + 1);
  }
  switch (k / 64) {
    case 0:
      return {cos_sum, sin_sum};
    case 1:
      return {-sin_sum, cos_sum};
    case 2:
      return {-cos_sum, -sin_sum};
    default:
      return {sin_sum, -cos_sum};
  }
}

// Webots' quintic fall-off 1 - 6 d^5 + 15 d^4 - 10 d^3 of the distance d to a lattice point.
double webots_falloff(double d) {
  const double d3 = d * d * d;
  return 1.0 - 6.0 * d3 * d * d + 15.0 * d3 * d - 10.0 * d3;
}

// a mod b for b > 0, never negative.
long long wrap(long long a, long long b) {
  const long long r = a % b;
  return r < 0 ? r + b : r;
}

}  // namespace

std::uint32_t webots_lcg_next(std::uint32_t state) {
  // The exact product is below 2^55; converting it rounds it to the nearest double, which
  // is what JavaScript's multiplication of the two doubles gives.
  const double product = static_cast<double>(std::uint64_t{1140671485} * state);
  const double sum = product + 12820163.0;
  return static_cast<std::uint32_t>(std::fmod(sum, 16777216.0));
}

WebotsPerlin::WebotsPerlin(std::uint32_t seed) {
  // Webots inserts 1, 2, .., 256 in turn, each at index (draw mod n) of the list so far,
  // where draw is the next LCG state and n the number being inserted (wbrandom.integer(n)
  // returns 1 + draw mod n and the proto splices at that minus one).
  std::vector<std::uint16_t> list;
  list.reserve(256);
  std::uint32_t state = seed;
  for (std::uint32_t n = 1; n <= 256; ++n) {
    state = webots_lcg_next(state);
    list.insert(list.begin() + static_cast<std::ptrdiff_t>(state % n),
                static_cast<std::uint16_t>(n));
  }
  for (std::size_t i = 0; i < perm_.size(); ++i) perm_[i] = list[i & 255U];
  for (int k = 0; k < 256; ++k) directions_[static_cast<std::size_t>(k)] = webots_direction(k);
}

double WebotsPerlin::surflet(double x, double y, long long gx, long long gy,
                             long long period) const {
  const double dx = x - static_cast<double>(gx);
  const double dy = y - static_cast<double>(gy);
  const auto inner =
      static_cast<std::size_t>(perm_[static_cast<std::size_t>(wrap(gx, period)) & 1023U]);
  const int hashed = perm_[(inner + static_cast<std::size_t>(wrap(gy, period))) & 1023U];
  const auto& dir = directions_[static_cast<std::size_t>(hashed - 1)];
  return webots_falloff(std::fabs(dx)) * webots_falloff(std::fabs(dy)) *
         (dx * dir[0] + dy * dir[1]);
}

double WebotsPerlin::noise(double x, double y, long long period) const {
  const auto ix = static_cast<long long>(std::floor(x));
  const auto iy = static_cast<long long>(std::floor(y));
  return surflet(x, y, ix, iy, period) + surflet(x, y, ix + 1, iy, period) +
         surflet(x, y, ix, iy + 1, period) + surflet(x, y, ix + 1, iy + 1, period);
}

double WebotsPerlin::fbm(double x, double y, int octaves) const {
  constexpr long long kPerlinSize = 128;  // the proto's perlinSize
  double sum = 0.0;
  for (int o = 0; o < octaves; ++o) {
    const double scale = std::ldexp(1.0, o);
    sum += std::ldexp(1.0, -o) * noise(x * scale, y * scale, kPerlinSize << o);
  }
  return sum;
}

HeightfieldGrid make_webots_uneven_heightfield(const TerrainSpec& spec) {
  HeightfieldGrid g;
  g.nx = spec.grid_points[0];
  g.ny = spec.grid_points[1];
  g.dx_m = spec.size_m[0] / (g.nx - 1);
  g.dy_m = spec.size_m[1] / (g.ny - 1);
  g.x0_m = spec.translation_m[0] - 0.5 * spec.size_m[0];
  g.y0_m = spec.translation_m[1] - 0.5 * spec.size_m[1];
  g.z_m.resize(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  const WebotsPerlin perlin(static_cast<std::uint32_t>(spec.seed));
  // Entry k of Webots' height list is the noise at (i, j) = (nx - 1 - k / ny, k % ny); the
  // ElevationGrid reads entry k as its point (k % nx, k / nx).
  for (std::size_t k = 0; k < g.z_m.size(); ++k) {
    const auto ny = static_cast<std::size_t>(g.ny);
    const auto i = static_cast<double>(static_cast<std::size_t>(g.nx) - 1 - k / ny);
    const auto j = static_cast<double>(k % ny);
    const double height = 0.5 * (1.0 + perlin.fbm(i / g.nx, j / g.ny, spec.octaves));
    g.z_m[k] = spec.translation_m[2] + height * spec.height_scale_m;
  }
  return g;
}

double bilinear_height_at(const HeightfieldGrid& grid, double x_m, double y_m) {
  if (grid.nx < 2 || grid.ny < 2) return grid.z_m.empty() ? 0.0 : grid.z_m.front();
  const double fx = std::clamp((x_m - grid.x0_m) / grid.dx_m, 0.0, grid.nx - 1.0);
  const double fy = std::clamp((y_m - grid.y0_m) / grid.dy_m, 0.0, grid.ny - 1.0);
  const int ix = std::min(static_cast<int>(fx), grid.nx - 2);
  const int iy = std::min(static_cast<int>(fy), grid.ny - 2);
  const double u = fx - ix;
  const double v = fy - iy;
  const double near_row = (1.0 - u) * grid.sample(ix, iy) + u * grid.sample(ix + 1, iy);
  const double far_row = (1.0 - u) * grid.sample(ix, iy + 1) + u * grid.sample(ix + 1, iy + 1);
  return (1.0 - v) * near_row + v * far_row;
}

GradientNoise::GradientNoise(std::uint64_t seed) {
  std::array<std::uint8_t, 256> p{};
  std::iota(p.begin(), p.end(), std::uint8_t{0});
  // Fisher-Yates with our own draws: std::shuffle's algorithm is not specified, so the same
  // seed could give other terrain on another standard library.
  std::mt19937_64 rng(seed);
  for (std::size_t i = p.size() - 1; i > 0; --i) {
    const std::size_t j = static_cast<std::size_t>(rng() % (i + 1));
    std::swap(p[i], p[j]);
  }
  for (std::size_t i = 0; i < 512; ++i) perm_[i] = p[i & 255U];
}

double GradientNoise::at(double x, double y) const {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const auto xi = static_cast<std::size_t>(static_cast<long long>(fx) & 255);
  const auto yi = static_cast<std::size_t>(static_cast<long long>(fy) & 255);
  const double xf = x - fx;
  const double yf = y - fy;
  const double u = fade(xf);
  const double v = fade(yf);
  const std::uint8_t aa = perm_[perm_[xi] + yi];
  const std::uint8_t ab = perm_[perm_[xi] + yi + 1];
  const std::uint8_t ba = perm_[perm_[xi + 1] + yi];
  const std::uint8_t bb = perm_[perm_[xi + 1] + yi + 1];
  const double x0 = lerp(grad(aa, xf, yf), grad(ba, xf - 1.0, yf), u);
  const double x1 = lerp(grad(ab, xf, yf - 1.0), grad(bb, xf - 1.0, yf - 1.0), u);
  return lerp(x0, x1, v);
}

double fbm(const GradientNoise& noise, double x, double y, int octaves) {
  double sum = 0.0;
  double amplitude = 1.0;
  double frequency = 1.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * noise.at(frequency * x, frequency * y);
    amplitude *= 0.5;
    frequency *= 2.0;
  }
  return sum;
}

HeightfieldGrid make_fbm_heightfield(const TerrainSpec& spec) {
  HeightfieldGrid g;
  g.dx_m = spec.resolution_m;
  g.dy_m = spec.resolution_m;
  g.nx = static_cast<int>(std::ceil(spec.size_m[0] / spec.resolution_m)) + 1;
  g.ny = static_cast<int>(std::ceil(spec.size_m[1] / spec.resolution_m)) + 1;
  g.x0_m = spec.centre_m[0] - 0.5 * (g.nx - 1) * g.dx_m;
  g.y0_m = spec.centre_m[1] - 0.5 * (g.ny - 1) * g.dy_m;
  g.z_m.resize(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  const GradientNoise noise(spec.seed);
  // Offsets keep the lattice zeros of the noise off the grid's own lines.
  constexpr double kShift = 0.37;
  for (int iy = 0; iy < g.ny; ++iy) {
    for (int ix = 0; ix < g.nx; ++ix) {
      const double x = g.x0_m + ix * g.dx_m;
      const double y = g.y0_m + iy * g.dy_m;
      g.z_m[static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.nx) +
            static_cast<std::size_t>(ix)] =
          fbm(noise, x / spec.feature_m[0] + kShift, y / spec.feature_m[1] + kShift, spec.octaves);
    }
  }
  const auto [lo, hi] = std::minmax_element(g.z_m.begin(), g.z_m.end());
  const double z_lo = *lo;
  const double span = *hi - *lo;
  for (double& z : g.z_m) z = span > 0.0 ? spec.height_m * (z - z_lo) / span : 0.0;
  return g;
}

}  // namespace wheg::engine
