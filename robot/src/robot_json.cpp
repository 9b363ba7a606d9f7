#include <wheg/robot/height_extension.hpp>
#include <wheg/robot/robot_json.hpp>

namespace wheg {
namespace {

nlohmann::json axis_json(const AxisDrive& a) {
  return {{"node_id", a.node_id}, {"belt_ratio", a.belt_ratio}, {"direction", a.direction}};
}

std::string_view rest_name(SuspensionRest::On on) {
  switch (on) {
    case SuspensionRest::On::bump_stop:
      return "bump_stop";
    case SuspensionRest::On::droop_stop:
      return "droop_stop";
    case SuspensionRest::On::spring:
      break;
  }
  return "spring";
}

nlohmann::json suspension_json(const Suspension& s, double load_n) {
  const SuspensionRest rest = suspension_rest(s, load_n);
  return {{"stroke_m", s.stroke_m},           {"neutral_m", s.neutral_m},
          {"stiffness_n_m", s.stiffness_n_m}, {"damping_n_s_m", s.damping_n_s_m},
          {"bump_stop", s.bump_stop},         {"static_load_n", rest.load_n},
          {"rests_on", rest_name(rest.on)},   {"static_travel_m", rest.travel_m},
          {"stop_load_n", rest.stop_load_n}};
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
    if (w.suspension) {
      wheels.back()["drive_box_kg"] = w.drive_box_mass_kg;
      wheels.back()["suspension"] = suspension_json(*w.suspension, suspension_load_n(r));
    }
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
