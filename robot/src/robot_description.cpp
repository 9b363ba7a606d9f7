#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

#include <wheg/robot/four_bar.hpp>
#include <wheg/robot/json_document.hpp>
#include <wheg/robot/json_reader.hpp>
#include <wheg/robot/robot_description.hpp>

namespace wheg {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

FourBar read_four_bar(JsonReader r) {
  FourBar fb;
  fb.AB_m = r.number("AB_m", Range::positive());
  fb.CB_m = r.number("CB_m", Range::positive());
  fb.DC_m = r.number("DC_m", Range::positive());
  fb.DA_m = r.number("DA_m", Range::positive());
  fb.AP_m = r.number("AP_m", Range::positive());
  fb.tip_radius_m = r.number("tip_radius_m", Range::non_negative());
  fb.alpha_AB_rad = r.number("alpha_AB_deg", {0.0, 180.0, true, true}) * kDegToRad;
  r.reject_unknown_keys();
  if (!r.ok()) return fb;
  // The arc must not be shorter than its own link pivot, and the hub radii must leave room.
  if (fb.AB_m >= fb.AP_m) r.fail("AB_m", "must be < AP_m (the link pivot lies on the arc)");
  if (fb.DC_m >= fb.DA_m) r.fail("DC_m", "must be < DA_m (inner hub inside the outer hub)");
  if (fb.CB_m + fb.DC_m < fb.DA_m - fb.AB_m) {
    r.fail("CB_m", "must be >= DA_m - AB_m - DC_m, or the linkage cannot close");
  }
  if (r.ok()) {
    // Lengths that pass one by one can still fail to close or fold the wrong way.
    if (auto s = kin::validate_four_bar(fb); !s) r.fail("CB_m", s.error().message);
  }
  return fb;
}

AxisDrive read_axis(JsonReader r) {
  AxisDrive axis;
  axis.node_id = r.integer("node_id", 0, 0x3F);
  auto stages = r.objects("belt_stages", 0, 4);
  axis.belt_ratio = 1.0;
  for (auto& stage : stages) {
    const double driven = stage.integer("driven_teeth", 1, 1000);
    const double driving = stage.integer("driving_teeth", 1, 1000);
    stage.reject_unknown_keys();
    axis.belt_ratio *= driven / driving;
  }
  axis.direction = r.integer("direction", -1, 1);
  if (r.ok() && axis.direction == 0) r.fail("direction", "must be +1 or -1");
  r.reject_unknown_keys();
  return axis;
}

std::string mm(double x_m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", 1e3 * x_m);
  return buf;
}

std::string newton(double f_n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f N", f_n);
  return buf;
}

// The slider's stroke and spring, and whether they hold `load_n` (the chassis' share) on
// level ground: with a bump stop any spring holds (what it cannot carry rests on the stop);
// without one the spring's rest under the load must lie within the stroke.
Suspension read_suspension(JsonReader r, double load_n) {
  Suspension s;
  s.stroke_m = r.number("stroke_m", {0.0, 0.2, true, false});
  s.neutral_m = r.number_or("neutral_m", 0.5 * s.stroke_m, Range::closed(0.0, 1.0));
  s.stiffness_n_m = r.number("stiffness_n_m", {0.0, 1e7, true, false});
  s.damping_n_s_m = r.number("damping_n_s_m", {0.0, 1e6, true, false});
  s.bump_stop = r.boolean_or("bump_stop", true);
  r.reject_unknown_keys();
  if (!r.ok() || s.bump_stop) return s;
  const SuspensionRest rest = suspension_rest(s, load_n);
  if (rest.spring_travel_m < 0.0) {
    r.fail("stiffness_n_m",
           "cannot hold the robot: the slider's share of the chassis weight (" + newton(load_n) +
               ") compresses the spring " + mm(load_n / s.stiffness_n_m) +
               " from its neutral, which lies " + mm(s.neutral_m) +
               " below the top of the stroke, and without a bump stop (bump_stop: false) "
               "nothing carries the rest: needs stiffness_n_m >= " +
               (s.neutral_m > 0.0 ? newton(load_n / s.neutral_m) + "/m" : "infinity") +
               ", a lower neutral_m or bump_stop: true");
  }
  return s;
}

WheelModule read_wheel(JsonReader r, double suspension_load_n) {
  WheelModule w;
  w.name = r.string("name");
  w.n_arcs = r.integer("n_arcs", 3, 12);
  w.four_bar = read_four_bar(r.object("four_bar"));
  auto masses = r.object("masses");
  w.outer_hub_mass_kg = masses.number("outer_hub_kg", Range::positive());
  w.inner_hub_mass_kg = masses.number("inner_hub_kg", Range::positive());
  w.arc_mass_kg = masses.number("arc_kg", Range::positive());
  w.drive_box_mass_kg = masses.number_or("drive_box_kg", 0.0, Range::closed(0.0, 100.0));
  masses.reject_unknown_keys();
  if (r.has("suspension")) {
    w.suspension = read_suspension(r.object("suspension"), suspension_load_n);
    if (r.ok() && w.drive_box_mass_kg == 0.0) {
      masses.fail("drive_box_kg",
                  "must be > 0 with a suspension (the slider's carriage needs a mass)");
    }
  } else if (r.ok() && w.drive_box_mass_kg > 0.0) {
    masses.fail("drive_box_kg",
                "must be 0 without a suspension (it rides on the slider): count it in "
                "chassis.mass_kg");
  }
  w.outer_axis = read_axis(r.object("outer_axis"));
  w.inner_axis = read_axis(r.object("inner_axis"));
  r.reject_unknown_keys();
  return w;
}

MotorModel read_motor(JsonReader r) {
  MotorModel m;
  m.torque_max_nm = r.number("torque_max_nm", Range::positive());
  m.speed_max_rad_s = r.number("speed_max_rad_s", Range::positive());
  m.pos_gain_1_s = r.number("pos_gain_1_s", Range::positive());
  m.vel_gain_nm_s = r.number("vel_gain_nm_s", Range::positive());
  m.vel_integrator_gain_nm = r.number("vel_integrator_gain_nm", Range::non_negative());
  m.rotor_inertia_kg_m2 = r.number("rotor_inertia_kg_m2", Range::non_negative());
  r.reject_unknown_keys();
  return m;
}

}  // namespace

double RobotDescription::total_mass_kg() const {
  double m = chassis.mass_kg;
  for (const auto& w : wheels) {
    m += w.outer_hub_mass_kg + w.inner_hub_mass_kg + w.n_arcs * w.arc_mass_kg;
    m += w.drive_box_mass_kg;  // 0 without a suspension: the sum keeps its bits
  }
  return m;
}

double suspension_load_n(const RobotDescription& robot) {
  return 0.25 * robot.sprung_mass_kg() * kStandardGravity_m_s2;
}

SuspensionRest suspension_rest(const Suspension& s, double load_n) {
  SuspensionRest rest;
  rest.load_n = load_n;
  // Travel x below the bump stop; the spring pushes the wheel down by k (neutral - x).
  rest.spring_travel_m = s.neutral_m - load_n / s.stiffness_n_m;
  if (rest.spring_travel_m < 0.0 && s.bump_stop) {
    rest.on = SuspensionRest::On::bump_stop;
    rest.travel_m = 0.0;
    rest.stop_load_n = load_n - s.stiffness_n_m * s.neutral_m;
  } else if (rest.spring_travel_m > s.stroke_m) {
    rest.on = SuspensionRest::On::droop_stop;  // preloaded: the spring pushes past the stroke
    rest.travel_m = s.stroke_m;
    rest.stop_load_n = s.stiffness_n_m * (s.neutral_m - s.stroke_m) - load_n;
  } else {
    rest.travel_m = rest.spring_travel_m;
  }
  return rest;
}

Expected<RobotDescription> parse_robot_description(std::string_view json_text) {
  auto doc = parse_json_document(json_text);
  if (!doc) return doc.error();
  JsonReader root(*doc, "");
  RobotDescription d;
  d.name = root.string("name");
  d.summary = root.string_or("summary", "");
  d.assumptions = root.strings_or("assumptions");
  d.wheel_base_m = root.number("wheel_base_m", Range::positive());
  d.track_width_m = root.number("track_width_m", Range::positive());
  const double centre_above_com_m =
      root.number_or("wheel_centre_above_com_m", 0.0, Range::closed(-1.0, 1.0));

  auto chassis = root.object("chassis");
  d.chassis.mass_kg = chassis.number("mass_kg", Range::positive());
  const auto size = chassis.numbers("size_m", 3, Range::positive());
  d.chassis.size_m = {size[0], size[1], size[2]};
  chassis.reject_unknown_keys();

  auto planetary = root.object("planetary");
  d.planetary.present = planetary.boolean_or("present", true);
  if (d.planetary.present) {
    d.planetary.sun_teeth = planetary.integer("sun_teeth", 6, 500);
    d.planetary.planet_teeth = planetary.integer("planet_teeth", 6, 500);
    d.planetary.ring_teeth = planetary.integer("ring_teeth", 6, 1500);
  } else {  // no stage: the teeth, if given, are only checked
    const Planetary none;
    d.planetary.sun_teeth = planetary.integer_or("sun_teeth", none.sun_teeth, 6, 500);
    d.planetary.planet_teeth = planetary.integer_or("planet_teeth", none.planet_teeth, 6, 500);
    d.planetary.ring_teeth = planetary.integer_or("ring_teeth", none.ring_teeth, 6, 1500);
  }
  planetary.reject_unknown_keys();
  if (root.ok() && d.planetary.sun_teeth + 2 * d.planetary.planet_teeth != d.planetary.ring_teeth) {
    planetary.fail("ring_teeth",
                   "must equal sun_teeth + 2 * planet_teeth (" +
                       std::to_string(d.planetary.sun_teeth + 2 * d.planetary.planet_teeth) +
                       ") for the planets to mesh");
  }

  d.motor = read_motor(root.object("motor"));
  const double load_n = suspension_load_n(d);  // the chassis is read: all it needs

  auto wheels = root.objects("wheels", kWheelCount, kWheelCount);
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    d.wheels[i] = read_wheel(wheels[i], load_n);
    // Wheel order: 0 front-left, 1 front-right, 2 rear-left, 3 rear-right; x forward, y left.
    const double x = (i < 2 ? 0.5 : -0.5) * d.wheel_base_m;
    const double y = (is_left_wheel(i) ? 0.5 : -0.5) * d.track_width_m;
    d.wheels[i].p_body_wheel_m = {x, y, centre_above_com_m};
  }
  if (root.ok()) {
    for (std::size_t i = 0; i < wheels.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        const int a = d.wheels[i].outer_axis.node_id, b = d.wheels[i].inner_axis.node_id;
        const int c = d.wheels[j].outer_axis.node_id, e = d.wheels[j].inner_axis.node_id;
        if (a == c || a == e || b == c || b == e) {
          wheels[i].fail("outer_axis.node_id", "CAN node ids must be unique across all axes");
        }
      }
      if (d.wheels[i].outer_axis.node_id == d.wheels[i].inner_axis.node_id) {
        wheels[i].fail("inner_axis.node_id", "must differ from outer_axis.node_id");
      }
    }
  }
  root.reject_unknown_keys();
  if (auto s = root.status(); !s) return s.error();
  return d;
}

Expected<RobotDescription> load_robot_description(const std::filesystem::path& file) {
  auto text = read_text_file(file, "robot description");
  if (!text) return text.error();
  auto parsed = parse_robot_description(*text);
  if (!parsed) {
    return Error{parsed.error().message, file.string() + ": " + parsed.error().field};
  }
  return parsed;
}

}  // namespace wheg
