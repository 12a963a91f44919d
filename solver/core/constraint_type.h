#pragma once
// The support-constraint classes of the paper's Fig. 9, shared by the scene
// truth (hv-scene/1) and the extracted model (hv-model/1).

#include <optional>
#include <string>
#include <string_view>

namespace hv {

enum class ConstraintType { kUnknown, kFree, kBounded, kRail, kAxis, kFixed };

/// "free", "bounded", "rail", "axis", "fixed", "unknown".
std::string_view ToString(ConstraintType type);
/// Inverse of ToString; nullopt for any other text.
std::optional<ConstraintType> ConstraintTypeFromString(std::string_view text);

/// Degrees of freedom relative to the parent (Fig. 9). Unknown has none defined.
struct DegreesOfFreedom {
  int translation = 0;
  int rotation = 0;
};
std::optional<DegreesOfFreedom> DofOf(ConstraintType type);

/// An interval [lo, hi] in metres.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool operator==(const Interval& o) const { return lo == o.lo && hi == o.hi; }
  bool operator!=(const Interval& o) const { return !(*this == o); }
};

}  // namespace hv
