// BVH motion capture: one reader for any hierarchy (3 or 6 channels on any joint, any rotation
// order per joint, End Sites, CRLF or LF, tabs or spaces) and forward kinematics to global joint
// positions in the file's own units and axes. Mapping onto our 25 joints is bvh_mapping.h.
//
// Validity rules (parseBvh refuses anything else with "<file>:<line>: <problem>"):
//  1. exactly one ROOT; joint names unique and non-empty; nesting depth <= 256;
//  2. CHANNELS lists 0-6 distinct channels among X/Y/Zposition and X/Y/Zrotation;
//  3. 1 <= Frames <= 10,000,000 and Frame Time > 0;
//  4. exactly Frames x (total channels) finite numbers follow Frame Time;
//  5. OFFSET and motion values lie within float32 range (|v| <= 3.4e38): clips store float32,
//     and a larger value would turn into inf or NaN there.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.h"

namespace xmogen {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;  // End Sites are named "<parent>_End"
  int parent = -1;
  Vec3 offset;
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // index of this joint's first value within a frame
  bool end_site = false;
};

struct BvhFile {
  std::vector<BvhJoint> joints;  // parents precede children
  int frames = 0;
  double frame_time_s = 0;
  int channels_per_frame = 0;
  std::vector<double> values;  // frames * channels_per_frame, angles in degrees

  double fps() const { return 1.0 / frame_time_s; }
  const double* frame(int f) const {
    return values.data() + static_cast<size_t>(f) * channels_per_frame;
  }
  int find(std::string_view name) const;  // joint index or -1
};

BvhFile parseBvh(std::string_view text, const std::string& source_name);
BvhFile readBvh(const std::filesystem::path& path);

// Global positions of every joint (End Sites included) at frame f, in file units. A joint with
// position channels takes them as its local translation (they replace OFFSET component-wise: the
// MANN dog's root OFFSET is non-zero although its position channels are absolute).
std::vector<Vec3> bvhGlobalPositions(const BvhFile& bvh, int frame);

// The rig's rest pose: every joint at the sum of its OFFSETs, no rotation (how the rig was
// built; importers read its up axis, proportions and units from it).
std::vector<Vec3> bvhRestPositions(const BvhFile& bvh);

}  // namespace xmogen
