#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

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

}  // namespace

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
