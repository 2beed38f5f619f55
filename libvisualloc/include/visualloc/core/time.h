// Time in the core: integer nanoseconds since an arbitrary epoch (files use
// the same). No ROS time type here; the node converts at its edge.
#pragma once

#include <cstdint>

namespace visualloc {

using TimeNs = std::int64_t;

constexpr double nsToSeconds(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }
constexpr TimeNs secondsToNs(double t_s) { return static_cast<TimeNs>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5)); }

}  // namespace visualloc
