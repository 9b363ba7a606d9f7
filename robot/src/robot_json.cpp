#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/robot_json.hpp>

namespace wheg {
namespace {

nlohmann::json axis_json(const AxisDrive& a) {
  return {{"node_id", a.node_id}, {"belt_ratio", a.belt_ratio}, {"direction", a.direction}};
}

}  // namespace

nlohmann::json robot_to_json(const RobotDescription& r) {
  nlohmann::json wheels = nlohmann::json::array();
  for (const auto& w : r.wheels) {
    const auto& fb = w.four_bar;
    wheels.push_back({{"name", w.name},
                      {"p_body_wheel_m", w.p_body_wheel_m},
                      {"n_arcs", w.n_arcs},
                      {"four_bar",
                       {{"AB_m", fb.AB_m},
                        {"CB_m", fb.CB_m},
                        {"DC_m", fb.DC_m},
                        {"DA_m", fb.DA_m},
                        {"AP_m", fb.AP_m},
                        {"tip_radius_m", fb.tip_radius_m},
                        {"alpha_AB_rad", fb.alpha_AB_rad}}},
                      {"outer_axis", axis_json(w.outer_axis)},
                      {"inner_axis", axis_json(w.inner_axis)}});
  }
  const kin::HeightRange range = kin::height_range(r);
  return {{"name", r.name},
          {"summary", r.summary},
          {"total_mass_kg", r.total_mass_kg()},
          {"wheel_base_m", r.wheel_base_m},
          {"track_width_m", r.track_width_m},
          {"height_range_m", {range.min_m, range.max_m}},
          {"planetary",
           {{"present", r.planetary.present},
            {"sun_teeth", r.planetary.sun_teeth},
            {"planet_teeth", r.planetary.planet_teeth},
            {"ring_teeth", r.planetary.ring_teeth}}},
          {"wheels", wheels},
          {"assumptions", r.assumptions}};
}

}  // namespace wheg
