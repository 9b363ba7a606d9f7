#pragma once
// The scene document of Session::scene_json(): terrain (a grid thinned to at most
// `max_grid` samples a side), obstacles with their ids, and the robot's parts with their
// shapes in part frames, in the order of Snapshot::parts.

#include <cstddef>
#include <cstdint>
#include <string>

#include <wheg/engine/world.hpp>

namespace wheg::engine {

std::string scene_document(const World& world, std::uint64_t revision, std::size_t max_grid);

}  // namespace wheg::engine
