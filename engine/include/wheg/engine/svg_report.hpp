#pragma once
// The figure of one scenario as a standalone SVG: the trials' paths seen from above over the
// terrain (heightfield shaded, obstacles as footprints), each trial in grey and their mean
// in red, the ideal circle of a turn in green (as in the paper's Figs. 5-7), and below it
// the wheel-centre height over time.

#include <string>

#include <wheg/engine/scenario_runner.hpp>

namespace wheg::engine {

std::string svg_report(const ScenarioResult& result);

}  // namespace wheg::engine
