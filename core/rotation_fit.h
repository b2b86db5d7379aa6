// Least-squares rotation between two sets of directions (Horn 1987, closed form with unit
// quaternions): used by the rotation solver for branching joints and by the importers to keep
// a branching joint's children rigid.
#pragma once

#include <vector>

#include "core/quat.h"

namespace xmogen {

// The unit quaternion q maximising sum_i w_i dot(to_i, q from_i). Returns false when the fit is
// not unique (every pair collinear: the top two eigenvalues coincide), leaving *q unchanged.
bool fitRotation(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                 const std::vector<double>& weight, Quat* q);

}  // namespace xmogen
