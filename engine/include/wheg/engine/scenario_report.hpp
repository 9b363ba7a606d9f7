#pragma once
// What `wheg run` writes about a run: summary.json (per scenario and per trial, every
// metric the scenario asked for, the expectations and their outcome) and a JUnit XML report
// (one testcase per scenario, a failure listing the broken expectations or failed trials).

#include <string>

#include <wheg/engine/scenario_runner.hpp>

namespace wheg::engine {

// The "scenarios" part depends only on the scenario files, the seeds and the physics, never
// on the number of workers; the "run" part holds the machine-dependent figures (wall time,
// jobs). NaN values are written as null.
std::string summary_json(const RunReport& report);

std::string junit_xml(const RunReport& report);

}  // namespace wheg::engine
