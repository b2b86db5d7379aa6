#include "core/gltf_export.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/bone_mesh.h"

namespace xmogen {

namespace {

// Appends data to the single buffer, each array as its own bufferView + accessor.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* model) : model_(model) { model_->buffers.emplace_back(); }

  // `target` = TINYGLTF_TARGET_ARRAY_BUFFER for vertex attributes, 0 for animation and skin data.
  int addFloats(const std::vector<float>& values, int type, int components, bool with_min_max,
                int target = 0) {
    const int accessor =
        addAccessor(values.data(), values.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                    type, values.size() / components, target);
    if (with_min_max) {
      tinygltf::Accessor& a = model_->accessors[accessor];
      a.minValues.assign(components, std::numeric_limits<double>::infinity());
      a.maxValues.assign(components, -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        const int c = static_cast<int>(i % components);
        a.minValues[c] = std::min<double>(a.minValues[c], values[i]);
        a.maxValues[c] = std::max<double>(a.maxValues[c], values[i]);
      }
    }
    return accessor;
  }

  // Unsigned bytes in groups of four (JOINTS_0 as VEC4): offsets stay 4-byte aligned.
  int addByteQuads(const std::vector<uint8_t>& values, int target) {
    return addAccessor(values.data(), values.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                       TINYGLTF_TYPE_VEC4, values.size() / 4, target);
  }

 private:
  int addAccessor(const void* bytes, size_t size, int component_type, int type, size_t count,
                  int target) {
    std::vector<unsigned char>& data = model_->buffers[0].data;
    const size_t offset = data.size();  // every array is a multiple of 4 bytes long
    data.resize(offset + size);
    std::memcpy(data.data() + offset, bytes, size);

    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = size;
    view.target = target;
    model_->bufferViews.push_back(view);

    tinygltf::Accessor accessor;
    accessor.bufferView = static_cast<int>(model_->bufferViews.size()) - 1;
    accessor.byteOffset = 0;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = count;
    model_->accessors.push_back(accessor);
    return static_cast<int>(model_->accessors.size()) - 1;
  }

  tinygltf::Model* model_;
};

void addSkeletonNodes(const RestSkeleton& rest, tinygltf::Model* model) {
  for (int j = 0; j < kNumJoints; ++j) {
    tinygltf::Node node;
    node.name = jointName(j);
    const Vec3& o = rest.offsets_m[j];
    node.translation = {o.x, o.y, o.z};
    for (int c = 1; c < kNumJoints; ++c)
      if (parentOf(c) == j) node.children.push_back(c);
    model->nodes.push_back(node);
  }
  tinygltf::Scene scene;
  scene.name = "xmogen";
  scene.nodes = {kPelvis};
  model->scenes.push_back(scene);
  model->defaultScene = 0;
}

void addSkin(const RestSkeleton& rest, BufferBuilder* buffers, tinygltf::Model* model) {
  // Rest rotations are identity, so the bind matrix is a translation and its inverse translates
  // by minus the rest position (column-major 4x4).
  std::vector<float> ibm;
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3& p = rest.positions_m[j];
    const float m[16] = {1, 0, 0, 0, 0,           1,           0,           0,
                         0, 0, 1, 0, float(-p.x), float(-p.y), float(-p.z), 1};
    ibm.insert(ibm.end(), m, m + 16);
  }
  tinygltf::Skin skin;
  skin.name = "xmogen_skeleton";
  skin.inverseBindMatrices = buffers->addFloats(ibm, TINYGLTF_TYPE_MAT4, 16, false);
  skin.skeleton = kPelvis;
  for (int j = 0; j < kNumJoints; ++j) skin.joints.push_back(j);
  model->skins.push_back(skin);
}

// glTF base colours are linear; the palette is sRGB.
double linearOfSrgb(uint8_t c) {
  const double v = c / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// The bone mesh (core/bone_mesh.h) as one mesh of a primitive per body part, each with its
// part's material, on a node of its own at the scene root with the skin: a skinned mesh's own
// transform is ignored by glTF, so it gets none and no parent.
void addBoneMesh(const RestSkeleton& rest, BufferBuilder* buffers, tinygltf::Model* model) {
  const BoneMesh bones = boneMesh(rest);
  tinygltf::Mesh mesh;
  mesh.name = "xmogen_bones";
  for (int part = 0; part < kNumBodyParts; ++part) {
    const BoneMeshPart& p = bones.parts[part];
    if (p.positions.empty()) continue;
    std::vector<float> positions, normals, weights;
    std::vector<uint8_t> joints;
    for (size_t v = 0; v < p.positions.size(); ++v) {
      for (double x : {p.positions[v].x, p.positions[v].y, p.positions[v].z})
        positions.push_back(static_cast<float>(x));
      for (double x : {p.normals[v].x, p.normals[v].y, p.normals[v].z})
        normals.push_back(static_cast<float>(x));
      joints.insert(joints.end(), {static_cast<uint8_t>(p.joints[v]), 0, 0, 0});
      weights.insert(weights.end(), {1, 0, 0, 0});
    }
    tinygltf::Material material;
    material.name = bodyPartName(static_cast<BodyPart>(part));
    const Rgb c = bodyPartRgb(static_cast<BodyPart>(part));
    material.pbrMetallicRoughness.baseColorFactor = {linearOfSrgb(c.r), linearOfSrgb(c.g),
                                                     linearOfSrgb(c.b), 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.7;
    model->materials.push_back(material);

    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.material = static_cast<int>(model->materials.size()) - 1;
    const int array = TINYGLTF_TARGET_ARRAY_BUFFER;
    primitive.attributes["POSITION"] =
        buffers->addFloats(positions, TINYGLTF_TYPE_VEC3, 3, true, array);
    primitive.attributes["NORMAL"] =
        buffers->addFloats(normals, TINYGLTF_TYPE_VEC3, 3, false, array);
    primitive.attributes["JOINTS_0"] = buffers->addByteQuads(joints, array);
    primitive.attributes["WEIGHTS_0"] =
        buffers->addFloats(weights, TINYGLTF_TYPE_VEC4, 4, false, array);
    mesh.primitives.push_back(primitive);
  }
  if (mesh.primitives.empty()) return;  // a skeleton with no bone long enough to draw
  model->meshes.push_back(mesh);
  tinygltf::Node node;
  node.name = "xmogen_bones";
  node.mesh = static_cast<int>(model->meshes.size()) - 1;
  node.skin = 0;
  model->nodes.push_back(node);
  model->scenes[0].nodes.push_back(static_cast<int>(model->nodes.size()) - 1);
}

void addAnimation(const std::string& name, const JointRotations& r, double fps,
                  BufferBuilder* buffers, tinygltf::Model* model) {
  std::vector<float> times(r.frames);
  for (int t = 0; t < r.frames; ++t) times[t] = static_cast<float>(t / fps);
  const int input = buffers->addFloats(times, TINYGLTF_TYPE_SCALAR, 1, true);

  tinygltf::Animation animation;
  animation.name = name;
  auto addChannel = [&](int node, const char* path, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    animation.channels.push_back(channel);
  };

  std::vector<float> root;
  for (const Vec3& p : r.root_m) root.insert(root.end(), {float(p.x), float(p.y), float(p.z)});
  addChannel(kPelvis, "translation", buffers->addFloats(root, TINYGLTF_TYPE_VEC3, 3, false));
  for (int j = 0; j < kNumJoints; ++j) {
    std::vector<float> q;
    q.reserve(4 * r.frames);
    for (int t = 0; t < r.frames; ++t) {
      const Quat u = r.local[t][j].normalized();
      q.insert(q.end(), {float(u.x), float(u.y), float(u.z), float(u.w)});  // glTF: x, y, z, w
    }
    addChannel(j, "rotation", buffers->addFloats(q, TINYGLTF_TYPE_VEC4, 4, false));
  }
  model->animations.push_back(animation);
}

}  // namespace

std::string gltfBinary(BodyPlan plan, const std::vector<GltfTake>& takes,
                       const GltfExportOptions& options) {
  if (takes.empty()) throw std::invalid_argument("glTF export: no takes to export");
  if (!(options.fps > 0)) throw std::invalid_argument("glTF export: fps must be > 0");
  std::vector<const MotionClip*> clips;
  for (const GltfTake& take : takes) {
    if (take.clip.frames < 1)
      throw std::invalid_argument("glTF export: take '" + take.name + "' has no frames");
    if (!(take.clip_fps > 0))
      throw std::invalid_argument("glTF export: take '" + take.name + "' has fps <= 0");
    clips.push_back(&take.clip);
  }
  const RestSkeleton rest = fitRestSkeleton(plan, clips);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "xmogen";
  BufferBuilder buffers(&model);
  addSkeletonNodes(rest, &model);
  addSkin(rest, &buffers, &model);
  if (options.bone_mesh) addBoneMesh(rest, &buffers, &model);
  for (size_t i = 0; i < takes.size(); ++i) {
    const GltfTake& take = takes[i];
    const JointRotations solved = solveRotations(take.clip, rest);
    const JointRotations out = resampleRotations(solved, take.clip_fps, options.fps);
    addAnimation(take.name.empty() ? "take" + std::to_string(i + 1) : take.name, out, options.fps,
                 &buffers, &model);
  }
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, true))
    throw std::runtime_error("glTF export: tinygltf could not serialise the model");
  return stream.str();
}

void exportGltf(const std::filesystem::path& path, BodyPlan plan,
                const std::vector<GltfTake>& takes, const GltfExportOptions& options) {
  writeFileAtomically(path, gltfBinary(plan, takes, options));
}

}  // namespace xmogen
