// Standard gravity, for Froude numbers v^2 / (g h) (gait transitions, stride, swing height) and
// ballistic flight times. One value for the zoo, the importer and the foot cleanup, so that the
// gaits the zoo synthesises and the gaits the cleanup infers from a speed agree.
#pragma once

namespace xmogen {

constexpr double kGravityMps2 = 9.81;  // m/s^2

}  // namespace xmogen
