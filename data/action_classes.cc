#include "data/action_classes.h"

namespace carnet::data {

int SteerClass(float steer, const ActionClassOptions& options) {
  if (steer < -options.steer_threshold) return 0;
  if (steer > options.steer_threshold) return 2;
  return 1;
}

int AccelerationClass(float throttle, float brake, const ActionClassOptions& options) {
  if (brake > 0.0f) return 0;
  if (throttle > options.full_throttle_above) return 2;
  if (throttle > 0.0f) return 1;
  return options.coasting_as_braking ? 0 : 1;  // coasting
}

int ActionClass(float throttle, float steer, float brake, const ActionClassOptions& options) {
  return AccelerationClass(throttle, brake, options) * 3 + SteerClass(steer, options);
}

}  // namespace carnet::data
