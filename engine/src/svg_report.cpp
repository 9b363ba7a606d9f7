#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

#include <wheg/core/rotation.hpp>
#include <wheg/engine/svg_report.hpp>

namespace wheg::engine {
namespace {

constexpr double kWidth_px = 900.0;
constexpr double kPad_px = 50.0;
constexpr double kTopMaxHeight_px = 520.0;
constexpr double kHeightPanel_px = 220.0;
constexpr double kMargin_m = 0.3;
constexpr double kMinExtent_m = 1.0;
constexpr int kMaxCells = 110;  // heightfield shading, cells along the longer side

struct P2 {
  double x = 0.0;
  double y = 0.0;
};

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", x);
  return buf;
}

std::string label(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", std::fabs(x) < 1e-12 ? 0.0 : x);
  return buf;
}

std::string escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else
      out += c;
  }
  return out;
}

// Andrew's monotone chain.
std::vector<P2> convex_hull(std::vector<P2> pts) {
  std::sort(pts.begin(), pts.end(),
            [](const P2& a, const P2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (pts.size() < 3) return pts;
  auto cross = [](const P2& o, const P2& a, const P2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<P2> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

// The shape's outline seen from above (world x, y) and its top.
std::vector<P2> footprint(const Shape& s, double& top_m) {
  std::vector<Vec3> local;
  switch (s.kind) {
    case ShapeKind::plane:
      return {};
    case ShapeKind::box:
      for (int i = 0; i < 8; ++i) {
        local.push_back({(i & 1 ? 0.5 : -0.5) * s.size_m[0], (i & 2 ? 0.5 : -0.5) * s.size_m[1],
                         (i & 4 ? 0.5 : -0.5) * s.size_m[2]});
      }
      break;
    case ShapeKind::sphere:
    case ShapeKind::capsule:
    case ShapeKind::cylinder: {
      const double half = s.kind == ShapeKind::sphere ? 0.0 : 0.5 * s.length_m;
      const bool round_ends = s.kind != ShapeKind::cylinder;
      std::vector<P2> pts;
      top_m = -std::numeric_limits<double>::infinity();
      for (double z : {-half, half}) {
        const Vec3 c = math::add(s.pose.p_m, math::rotate(s.pose.q, {0.0, 0.0, z}));
        for (int i = 0; i < 24; ++i) {
          const double a = 2.0 * std::numbers::pi * i / 24.0;
          if (round_ends) {
            // A sphere seen from above is a circle about its centre, whatever the rotation.
            pts.push_back({c[0] + s.radius_m * std::cos(a), c[1] + s.radius_m * std::sin(a)});
            top_m = std::max(top_m, c[2] + s.radius_m);
          } else {
            const Vec3 w = math::add(
                s.pose.p_m,
                math::rotate(s.pose.q, {s.radius_m * std::cos(a), s.radius_m * std::sin(a), z}));
            pts.push_back({w[0], w[1]});
            top_m = std::max(top_m, w[2]);
          }
        }
      }
      return convex_hull(std::move(pts));
    }
    case ShapeKind::mesh:
      for (std::size_t i = 0; i + 2 < s.vertices_m.size(); i += 3) {
        local.push_back({s.vertices_m[i], s.vertices_m[i + 1], s.vertices_m[i + 2]});
      }
      break;
  }
  std::vector<P2> pts;
  top_m = -std::numeric_limits<double>::infinity();
  for (const auto& v : local) {
    const Vec3 w = math::add(s.pose.p_m, math::rotate(s.pose.q, v));
    pts.push_back({w[0], w[1]});
    top_m = std::max(top_m, w[2]);
  }
  return convex_hull(std::move(pts));
}

std::string grey(double t) {  // t in [0, 1]: dark (low) to light (high)
  const int g = static_cast<int>(std::lround(90.0 + 150.0 * std::clamp(t, 0.0, 1.0)));
  char buf[16];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", g, g, std::min(255, g + 8));
  return buf;
}

double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10.0 * mag;
}

// The mean path: trial positions averaged sample by sample over the common length.
std::vector<TracePoint> mean_trace(const std::vector<TrialResult>& trials) {
  std::size_t n = std::numeric_limits<std::size_t>::max();
  std::size_t used = 0;
  for (const auto& t : trials) {
    if (t.trace.empty()) continue;
    n = std::min(n, t.trace.size());
    ++used;
  }
  if (used == 0) return {};
  std::vector<TracePoint> out(n);
  for (const auto& t : trials) {
    if (t.trace.empty()) continue;
    for (std::size_t i = 0; i < n; ++i) {
      out[i].t_s = t.trace[i].t_s;
      out[i].x_m += t.trace[i].x_m / static_cast<double>(used);
      out[i].y_m += t.trace[i].y_m / static_cast<double>(used);
      out[i].height_m += t.trace[i].height_m / static_cast<double>(used);
    }
  }
  return out;
}

}  // namespace

std::string svg_report(const ScenarioResult& result) {
  const PreparedScenario& p = *result.prepared;
  const Scenario& sc = p.scenario;
  const StaticGeometry& ground = result.ground;

  // --- bounds of the top view ----------------------------------------------------------
  double x0 = std::numeric_limits<double>::infinity();
  double x1 = -x0;
  double y0 = x0;
  double y1 = -x0;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  for (const auto& t : result.trials) {
    for (const auto& q : t.trace) grow(q.x_m, q.y_m);
  }
  // The ideal circle of a steady turn (radius v / w, centre to the left of the start).
  std::optional<std::array<double, 3>> circle;
  P2 start{p.scene.start.position_m[0], p.scene.start.position_m[1]};
  double start_yaw = p.scene.start.yaw_rad;
  if (sc.start.position_m) start = {(*sc.start.position_m)[0], (*sc.start.position_m)[1]};
  if (sc.start.yaw_rad) start_yaw = *sc.start.yaw_rad;
  if (!result.trials.empty() && !result.trials.front().trace.empty()) {
    start = {result.trials.front().trace.front().x_m, result.trials.front().trace.front().y_m};
  }
  for (const auto& e : sc.timeline) {
    if (e.command.w_rad_s != 0.0 && e.command.v_m_s != 0.0) {
      const double r = e.command.v_m_s / e.command.w_rad_s;
      circle = std::array<double, 3>{start.x - r * std::sin(start_yaw),
                                     start.y + r * std::cos(start_yaw), std::fabs(r)};
    }
  }
  if (!std::isfinite(x0)) {
    x0 = x1 = start.x;
    y0 = y1 = start.y;
  }
  if (circle && (*circle)[2] < 5.0) {
    grow((*circle)[0] - (*circle)[2], (*circle)[1] - (*circle)[2]);
    grow((*circle)[0] + (*circle)[2], (*circle)[1] + (*circle)[2]);
  }
  x0 -= kMargin_m;
  x1 += kMargin_m;
  y0 -= kMargin_m;
  y1 += kMargin_m;
  if (x1 - x0 < kMinExtent_m) {
    const double c = 0.5 * (x0 + x1);
    x0 = c - 0.5 * kMinExtent_m;
    x1 = c + 0.5 * kMinExtent_m;
  }
  if (y1 - y0 < kMinExtent_m) {
    const double c = 0.5 * (y0 + y1);
    y0 = c - 0.5 * kMinExtent_m;
    y1 = c + 0.5 * kMinExtent_m;
  }
  const double plot_w = kWidth_px - 2.0 * kPad_px;
  double scale = plot_w / (x1 - x0);
  if ((y1 - y0) * scale > kTopMaxHeight_px) {
    scale = kTopMaxHeight_px / (y1 - y0);
    // Widen the x range to keep the panel width.
    const double c = 0.5 * (x0 + x1);
    x0 = c - 0.5 * plot_w / scale;
    x1 = c + 0.5 * plot_w / scale;
  }
  const double top_h = (y1 - y0) * scale;
  const double top_y = 60.0;
  auto px = [&](double x) { return kPad_px + (x - x0) * scale; };
  auto py = [&](double y) { return top_y + (y1 - y) * scale; };

  const double height_y = top_y + top_h + 60.0;
  const double total_h = height_y + kHeightPanel_px + 45.0;

  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(kWidth_px) << "\" height=\""
    << num(total_h) << "\" viewBox=\"0 0 " << num(kWidth_px) << " " << num(total_h)
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << num(kPad_px) << "\" y=\"22\" font-size=\"16\" font-weight=\"bold\">"
    << escape(sc.name) << "</text>\n";
  o << "<text x=\"" << num(kPad_px) << "\" y=\"40\">" << escape(sc.controller) << " on "
    << escape(p.scene.name) << ", " << result.trials.size() << " trials, " << to_string(p.fidelity)
    << "; grey: trials, red: mean" << (circle ? ", green: ideal turn" : "") << "</text>\n";
  o << "<defs><clipPath id=\"top\"><rect x=\"" << num(px(x0)) << "\" y=\"" << num(py(y1))
    << "\" width=\"" << num(plot_w) << "\" height=\"" << num(top_h) << "\"/></clipPath>"
    << "<clipPath id=\"hgt\"><rect x=\"" << num(kPad_px) << "\" y=\"" << num(height_y)
    << "\" width=\"" << num(plot_w) << "\" height=\"" << num(kHeightPanel_px)
    << "\"/></clipPath></defs>\n";

  // --- terrain -------------------------------------------------------------------------
  o << "<g clip-path=\"url(#top)\">\n";
  o << "<rect x=\"" << num(px(x0)) << "\" y=\"" << num(py(y1)) << "\" width=\"" << num(plot_w)
    << "\" height=\"" << num(top_h) << "\" fill=\"#f4f4f0\"/>\n";
  if (ground.heightfield) {
    const HeightfieldGrid& hf = *ground.heightfield;
    const double cell = std::max((x1 - x0), (y1 - y0)) / kMaxCells;
    const int nx = static_cast<int>(std::ceil((x1 - x0) / cell));
    const int ny = static_cast<int>(std::ceil((y1 - y0) / cell));
    const double zmin = hf.min_z_m();
    const double zmax = hf.max_z_m();
    const double span = zmax > zmin ? zmax - zmin : 1.0;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const double cx = x0 + (i + 0.5) * cell;
        const double cy = y0 + (j + 0.5) * cell;
        if (!hf.contains(cx, cy)) continue;
        o << "<rect x=\"" << num(px(x0 + i * cell)) << "\" y=\"" << num(py(y0 + (j + 1) * cell))
          << "\" width=\"" << num(cell * scale + 0.6) << "\" height=\"" << num(cell * scale + 0.6)
          << "\" fill=\"" << grey((hf.height_at(cx, cy) - zmin) / span) << "\"/>";
      }
      o << "\n";
    }
  }
  for (const auto& s : ground.shapes) {
    double top = 0.0;
    const auto hull = footprint(s, top);
    if (hull.size() < 3) continue;
    o << "<polygon fill=\"#b08050\" fill-opacity=\"0.55\" stroke=\"#6a4a2a\" stroke-width=\"0.8\""
      << " points=\"";
    for (const auto& q : hull) o << num(px(q.x)) << "," << num(py(q.y)) << " ";
    o << "\"><title>" << escape(s.label) << " (top " << label(std::round(top * 1000.0) / 1000.0)
      << " m)</title></polygon>\n";
  }
  // Grid.
  const double gs = nice_step(std::max(x1 - x0, y1 - y0), 8);
  for (double gx = std::ceil(x0 / gs) * gs; gx <= x1; gx += gs) {
    o << "<line x1=\"" << num(px(gx)) << "\" y1=\"" << num(py(y1)) << "\" x2=\"" << num(px(gx))
      << "\" y2=\"" << num(py(y0)) << "\" stroke=\"#000\" stroke-opacity=\"0.12\"/>";
  }
  for (double gy = std::ceil(y0 / gs) * gs; gy <= y1; gy += gs) {
    o << "<line x1=\"" << num(px(x0)) << "\" y1=\"" << num(py(gy)) << "\" x2=\"" << num(px(x1))
      << "\" y2=\"" << num(py(gy)) << "\" stroke=\"#000\" stroke-opacity=\"0.12\"/>";
  }
  o << "\n";
  if (circle) {
    o << "<circle cx=\"" << num(px((*circle)[0])) << "\" cy=\"" << num(py((*circle)[1]))
      << "\" r=\"" << num((*circle)[2] * scale)
      << "\" fill=\"none\" stroke=\"#2a9d3a\" stroke-width=\"2\" stroke-dasharray=\"6 4\"/>\n";
  }
  auto polyline = [&](const std::vector<TracePoint>& tr, const char* style) {
    if (tr.size() < 2) return;
    o << "<polyline fill=\"none\" " << style << " points=\"";
    for (const auto& q : tr) o << num(px(q.x_m)) << "," << num(py(q.y_m)) << " ";
    o << "\"/>\n";
  };
  for (const auto& t : result.trials) {
    polyline(t.trace, "stroke=\"#555\" stroke-opacity=\"0.6\" stroke-width=\"1.2\"");
  }
  const auto mean = mean_trace(result.trials);
  polyline(mean, "stroke=\"#d22\" stroke-width=\"2.2\"");
  o << "<circle cx=\"" << num(px(start.x)) << "\" cy=\"" << num(py(start.y))
    << "\" r=\"4\" fill=\"#1a5fb4\"/>\n";
  o << "</g>\n";
  o << "<rect x=\"" << num(px(x0)) << "\" y=\"" << num(py(y1)) << "\" width=\"" << num(plot_w)
    << "\" height=\"" << num(top_h) << "\" fill=\"none\" stroke=\"#333\"/>\n";
  for (double gx = std::ceil(x0 / gs) * gs; gx <= x1; gx += gs) {
    o << "<text x=\"" << num(px(gx)) << "\" y=\"" << num(py(y0) + 15)
      << "\" text-anchor=\"middle\">" << label(gx) << "</text>";
  }
  for (double gy = std::ceil(y0 / gs) * gs; gy <= y1; gy += gs) {
    o << "<text x=\"" << num(px(x0) - 6) << "\" y=\"" << num(py(gy) + 4)
      << "\" text-anchor=\"end\">" << label(gy) << "</text>";
  }
  o << "\n<text x=\"" << num(px(x1)) << "\" y=\"" << num(py(y0) + 30)
    << "\" text-anchor=\"end\">x [m]</text><text transform=\"translate(14 "
    << num(py(0.5 * (y0 + y1))) << ") rotate(-90)\" text-anchor=\"middle\">y [m]</text>\n";

  // --- height over time ----------------------------------------------------------------
  double hmin = std::numeric_limits<double>::infinity();
  double hmax = -hmin;
  for (const auto& t : result.trials) {
    for (const auto& q : t.trace) {
      hmin = std::min(hmin, q.height_m);
      hmax = std::max(hmax, q.height_m);
    }
  }
  if (!std::isfinite(hmin)) {
    hmin = 0.0;
    hmax = 0.2;
  }
  if (hmax - hmin < 0.01) {
    const double c = 0.5 * (hmin + hmax);
    hmin = c - 0.005;
    hmax = c + 0.005;
  }
  const double pad = 0.05 * (hmax - hmin);
  hmin -= pad;
  hmax += pad;
  const double tmax = sc.duration_s;
  auto tx = [&](double t) { return kPad_px + t / tmax * plot_w; };
  auto hy = [&](double h) { return height_y + (hmax - h) / (hmax - hmin) * kHeightPanel_px; };
  o << "<text x=\"" << num(kPad_px) << "\" y=\"" << num(height_y - 10)
    << "\">wheel-centre height above the ground under the chassis [m]; metrics from t = "
    << label(sc.metrics_from_s) << " s (dashed)</text>\n";
  o << "<g clip-path=\"url(#hgt)\">\n";
  const double hs = nice_step(hmax - hmin, 5);
  for (double h = std::ceil(hmin / hs) * hs; h <= hmax; h += hs) {
    o << "<line x1=\"" << num(tx(0)) << "\" y1=\"" << num(hy(h)) << "\" x2=\"" << num(tx(tmax))
      << "\" y2=\"" << num(hy(h)) << "\" stroke=\"#000\" stroke-opacity=\"0.12\"/>";
  }
  o << "<line x1=\"" << num(tx(sc.metrics_from_s)) << "\" y1=\"" << num(height_y) << "\" x2=\""
    << num(tx(sc.metrics_from_s)) << "\" y2=\"" << num(height_y + kHeightPanel_px)
    << "\" stroke=\"#1a5fb4\" stroke-dasharray=\"4 3\"/>\n";
  auto hline = [&](const std::vector<TracePoint>& tr, const char* style) {
    if (tr.size() < 2) return;
    o << "<polyline fill=\"none\" " << style << " points=\"";
    for (const auto& q : tr) o << num(tx(q.t_s)) << "," << num(hy(q.height_m)) << " ";
    o << "\"/>\n";
  };
  for (const auto& t : result.trials) {
    hline(t.trace, "stroke=\"#555\" stroke-opacity=\"0.5\" stroke-width=\"1\"");
  }
  hline(mean, "stroke=\"#d22\" stroke-width=\"1.8\"");
  o << "</g>\n";
  o << "<rect x=\"" << num(kPad_px) << "\" y=\"" << num(height_y) << "\" width=\"" << num(plot_w)
    << "\" height=\"" << num(kHeightPanel_px) << "\" fill=\"none\" stroke=\"#333\"/>\n";
  for (double h = std::ceil(hmin / hs) * hs; h <= hmax; h += hs) {
    o << "<text x=\"" << num(kPad_px - 6) << "\" y=\"" << num(hy(h) + 4)
      << "\" text-anchor=\"end\">" << label(std::round(h * 1e4) / 1e4) << "</text>";
  }
  const double ts = nice_step(tmax, 10);
  for (double t = 0.0; t <= tmax + 1e-9; t += ts) {
    o << "<text x=\"" << num(tx(t)) << "\" y=\"" << num(height_y + kHeightPanel_px + 15)
      << "\" text-anchor=\"middle\">" << label(t) << "</text>";
  }
  o << "\n<text x=\"" << num(tx(tmax)) << "\" y=\"" << num(height_y + kHeightPanel_px + 32)
    << "\" text-anchor=\"end\">t [s]</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace wheg::engine
