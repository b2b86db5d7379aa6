// The body part each joint belongs to, which the previews colour (trunk, left, right, tail).
#pragma once

#include "core/skeleton.h"

namespace xmogen {

enum class BodyPart { kTrunk, kLeft, kRight, kTail };  // trunk = pelvis, spine, neck, head

// Body part of bone parent(j)->j, coloured by its child joint j (the pelvis counts as trunk).
BodyPart bodyPartOf(int joint);

}  // namespace xmogen
