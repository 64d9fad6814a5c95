// The 9 action classes of SPEC 2.2 from logged controls:
//   class = acceleration_class * 3 + steer_class
//   steer_class:  steer < -0.05 -> 0, steer > 0.05 -> 2, otherwise 1
//                 (exactly +-0.05 is straight).
//   acceleration_class, first rule that applies:
//     braking        brake > 0                               -> 0
//     full throttle  throttle > full_throttle_above (0.5)    -> 2
//     partial        0 < throttle <= 0.5                     -> 1
//     coasting       throttle == 0 and brake == 0            -> 1
//                    (0 with coasting_as_braking, the reference code's quirk)
//
// Where "full throttle" comes from: the spec names it but gives no number.
// 0.5 is the boundary that makes both data sources agree: the Udacity
// preprocessing (SPEC 2.3) quantises throttle to {0, 0.5, 1}, where 0.5 is
// partial and 1 full; and the RL action mapping (SPEC 4) drives acc = +3 as
// throttle 1, acc = 0 as coasting and acc = -3 as brake 0.375, so with these
// rules controls -> class is the inverse of action -> controls (tested).
#ifndef CARNET_DATA_ACTION_CLASSES_H_
#define CARNET_DATA_ACTION_CLASSES_H_

namespace carnet::data {

inline constexpr int kNumActionClasses = 9;

struct ActionClassOptions {
  float steer_threshold = 0.05f;      // SPEC 2.2
  float full_throttle_above = 0.5f;   // see above
  bool coasting_as_braking = false;   // the reference code's quirk (SPEC 2.2)
};

int SteerClass(float steer, const ActionClassOptions& options = ActionClassOptions());
int AccelerationClass(float throttle, float brake, const ActionClassOptions& options = ActionClassOptions());
// acceleration_class * 3 + steer_class, in [0, 9).
int ActionClass(float throttle, float steer, float brake, const ActionClassOptions& options = ActionClassOptions());

}  // namespace carnet::data

#endif  // CARNET_DATA_ACTION_CLASSES_H_
