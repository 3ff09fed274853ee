#include "engine/actuators.h"

#include <algorithm>

namespace ctcr::engine {

robot::Joints StepActuators(const robot::Joints& q, const robot::Joints& target,
                            const JointSpeeds& max_speed, double dt_s) {
  robot::Joints out = q;
  for (int i = 0; i < 6; ++i) {
    const double reach = max_speed[i] * dt_s;
    out[i] = q[i] + std::clamp(target[i] - q[i], -reach, reach);
  }
  return out;
}

}  // namespace ctcr::engine
