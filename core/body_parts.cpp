#include "core/body_parts.h"

#include <string_view>

namespace xmogen {

BodyPart bodyPartOf(int joint) {
  if (joint == kTail1 || joint == kTail2 || joint == kTail3) return BodyPart::kTail;
  const std::string_view name = jointName(joint);
  if (name.substr(0, 5) == "left_") return BodyPart::kLeft;
  if (name.substr(0, 6) == "right_") return BodyPart::kRight;
  return BodyPart::kTrunk;
}

}  // namespace xmogen
