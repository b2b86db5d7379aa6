// The body part each joint belongs to, which the previews and the glTF bone mesh colour (trunk,
// left, right, tail), with the one palette they share.
#pragma once

#include "core/indexed_image.h"
#include "core/skeleton.h"

namespace xmogen {

enum class BodyPart { kTrunk, kLeft, kRight, kTail };  // trunk = pelvis, spine, neck, head
constexpr int kNumBodyParts = 4;

// Body part of bone parent(j)->j, coloured by its child joint j (the pelvis counts as trunk).
BodyPart bodyPartOf(int joint);

// The previews' colour of a part (sRGB): left blue, right orange-red, as animation tools show
// sides, so that a mirrored motion is seen at a glance.
Rgb bodyPartRgb(BodyPart part);
const char* bodyPartName(BodyPart part);  // "trunk", "left", "right", "tail"

// Bones shorter than this are not drawn (the zero-length tail of a tailless species).
constexpr double kMinDrawnBoneM = 1e-4;

}  // namespace xmogen
