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
  switch (part) {
    case BodyPart::kTrunk:
      return {72, 82, 100};
    case BodyPart::kLeft:
      return {40, 112, 220};
    case BodyPart::kRight:
      return {222, 84, 48};
    case BodyPart::kTail:
      return {150, 92, 200};
  }
  return {0, 0, 0};
}

const char* bodyPartName(BodyPart part) {
  switch (part) {
    case BodyPart::kTrunk:
      return "trunk";
    case BodyPart::kLeft:
      return "left";
    case BodyPart::kRight:
      return "right";
    case BodyPart::kTail:
      return "tail";
  }
  return "";
}

}  // namespace xmogen
