// Key codes the studio reads from io.KeysDown[]: GLFW's (what ImGui's GLFW backend stores and
// what the headless host and the tests inject), named here so ui/ needs no GLFW header.
#pragma once

namespace xmogen::ui::keys {

constexpr int kSpace = 32;
constexpr int kS = 83;
constexpr int kZ = 90;
constexpr int kA = 65, kC = 67, kV = 86, kX = 88, kY = 89;
constexpr int kEscape = 256, kEnter = 257, kTab = 258, kBackspace = 259, kInsert = 260,
              kDelete = 261, kRight = 262, kLeft = 263, kDown = 264, kUp = 265, kPageUp = 266,
              kPageDown = 267, kHome = 268, kEnd = 269, kKeypadEnter = 335;
constexpr int kLeftShift = 340, kLeftControl = 341, kLeftAlt = 342, kLeftSuper = 343,
              kRightShift = 344, kRightControl = 345, kRightAlt = 346, kRightSuper = 347;

}  // namespace xmogen::ui::keys
