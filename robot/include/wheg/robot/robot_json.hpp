#pragma once
// A robot description as one JSON object, with values derived from it (total mass, the
// legged height range): what `wheg robot` prints and what `get robot` answers.

#include <nlohmann/json.hpp>

#include <wheg/robot/robot_description.hpp>

namespace wheg {

nlohmann::json robot_to_json(const RobotDescription& robot);

}  // namespace wheg
