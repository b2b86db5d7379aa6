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

Rgb bodyPartRgb(BodyPart part) {
  static constexpr Rgb kColours[kNumBodyParts] = {
      {72, 82, 100}, {40, 112, 220}, {222, 84, 48}, {150, 92, 200}};  // trunk, left, right, tail
  return kColours[static_cast<int>(part)];
}

const char* bodyPartName(BodyPart part) {
  static constexpr const char* kNames[kNumBodyParts] = {"trunk", "left", "right", "tail"};
  return kNames[static_cast<int>(part)];
}

}  // namespace xmogen
