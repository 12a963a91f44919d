#include "solver/core/constraint_type.h"

#include <array>
#include <utility>

namespace hv {
namespace {

constexpr std::array<std::pair<ConstraintType, std::string_view>, 6> kNames{{
    {ConstraintType::kUnknown, "unknown"},
    {ConstraintType::kFree, "free"},
    {ConstraintType::kBounded, "bounded"},
    {ConstraintType::kRail, "rail"},
    {ConstraintType::kAxis, "axis"},
    {ConstraintType::kFixed, "fixed"},
}};

}  // namespace

std::string_view ToString(ConstraintType type) {
  for (const auto& [t, name] : kNames) {
    if (t == type) return name;
  }
  return "invalid";
}

std::optional<ConstraintType> ConstraintTypeFromString(std::string_view text) {
  for (const auto& [t, name] : kNames) {
    if (name == text) return t;
  }
  return std::nullopt;
}

std::optional<DegreesOfFreedom> DofOf(ConstraintType type) {
  switch (type) {
    case ConstraintType::kFree:
      return DegreesOfFreedom{2, 1};
    case ConstraintType::kBounded:
      return DegreesOfFreedom{2, 1};
    case ConstraintType::kRail:
      return DegreesOfFreedom{1, 0};
    case ConstraintType::kAxis:
      return DegreesOfFreedom{0, 1};
    case ConstraintType::kFixed:
      return DegreesOfFreedom{0, 0};
    case ConstraintType::kUnknown:
      break;
  }
  return std::nullopt;
}

}  // namespace hv
