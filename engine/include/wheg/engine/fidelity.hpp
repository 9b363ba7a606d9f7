#pragma once
// How much of the leg-wheel the physics models.

#include <optional>
#include <string_view>

namespace wheg::engine {

// articulated: every arc is a body hinged to the outer hub, the four-bar closed to the inner
//              hub by a fixed-distance joint B-C.
// reduced:     the arcs are collision shapes on the outer hub, placed by the four-bar FK
//              each step from the measured hub offset; the offset is a 1-DOF model.
enum class Fidelity { articulated = 0, reduced = 1 };

constexpr std::string_view to_string(Fidelity fidelity) {
  return fidelity == Fidelity::articulated ? "articulated" : "reduced";
}

inline std::optional<Fidelity> parse_fidelity(std::string_view text) {
  if (text == "articulated") return Fidelity::articulated;
  if (text == "reduced") return Fidelity::reduced;
  return std::nullopt;
}

}  // namespace wheg::engine
