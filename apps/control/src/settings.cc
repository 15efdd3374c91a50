#include "spatialchain/control/settings.h"

#include <cmath>
#include <string>

namespace spatialchain {
namespace {

bool Fail(std::string* why, const std::string& what) {
  if (why) *why = what;
  return false;
}

}  // namespace

bool PerceptionSettings::IsValid(std::string* why) const {
  if (!(radius > 0.0) || !std::isfinite(radius))
    return Fail(why, "radius must be finite and > 0, got " + std::to_string(radius));
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    return Fail(why, "resolution must be finite and > 0, got " + std::to_string(resolution));
  if (!(max_obstacle_speed >= 0.0) || !std::isfinite(max_obstacle_speed))
    return Fail(why, "max_obstacle_speed must be finite and >= 0, got " +
                         std::to_string(max_obstacle_speed));
  if (!(track_horizon >= 0.0) || !std::isfinite(track_horizon))
    return Fail(why, "track_horizon must be finite and >= 0, got " + std::to_string(track_horizon));
  if (!(memory >= 0.0) || !std::isfinite(memory))
    return Fail(why, "memory must be finite and >= 0, got " + std::to_string(memory));
  return true;
}

bool ControllerSettings::IsValid(std::string* why) const {
  if (!(dt > 0.0) || !std::isfinite(dt)) return Fail(why, "dt must be > 0, got " + std::to_string(dt));
  if (max_iterations < 1)
    return Fail(why, "max_iterations must be >= 1, got " + std::to_string(max_iterations));
  if (!(recovery_fraction >= 0.0 && recovery_fraction <= 1.0))
    return Fail(why, "recovery_fraction must be in [0, 1], got " + std::to_string(recovery_fraction));
  if (command_delay_steps < 0)
    return Fail(why, "command_delay_steps must be >= 0, got " + std::to_string(command_delay_steps));
  if (!(period_reserve >= 0.0) || period_reserve >= dt)
    return Fail(why, "period_reserve must be in [0, dt), got " + std::to_string(period_reserve));
  const std::pair<const char*, double> nonneg[] = {
      {"alpha_margin", alpha_margin},
      {"collision_smoothing", collision_smoothing},
      {"region_margin", region_margin},
      {"guide_distance", guide_distance},
      {"guide_margin", guide_margin},
      {"guide_arm_half_width", guide_arm_half_width},
      {"guide_memory", guide_memory},
      {"tool_guide_inflation", tool_guide_inflation},
      {"tool_guide_margin", tool_guide_margin},
      {"base_weight", base_weight},
      {"tool_position_weight", tool_position_weight},
      {"tool_orientation_weight", tool_orientation_weight},
      {"control_weight", control_weight},
      {"posture_weight", posture_weight},
      {"stuck_progress", stuck_progress},
      {"recovery_time", recovery_time},
      {"backoff_distance", backoff_distance},
      {"pocket_radius", pocket_radius}};
  for (const auto& [name, v] : nonneg) {
    if (!(v >= 0.0) || !std::isfinite(v))
      return Fail(why, std::string(name) + " must be finite and >= 0, got " + std::to_string(v));
  }
  if (!(stuck_time > 0.0)) return Fail(why, "stuck_time must be > 0, got " + std::to_string(stuck_time));
  if (!(guide_resolution > 0.0))
    return Fail(why, "guide_resolution must be > 0, got " + std::to_string(guide_resolution));
  if (!(tool_guide_resolution > 0.0))
    return Fail(why, "tool_guide_resolution must be > 0, got " +
                         std::to_string(tool_guide_resolution));
  return alpha.IsValid(why);
}

}  // namespace spatialchain
