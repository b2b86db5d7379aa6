#include "core/gltf_export.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"

namespace xmogen {

namespace {

// Appends float data to the single buffer as its own bufferView + accessor; returns the accessor.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* model) : model_(model) { model_->buffers.emplace_back(); }

  int addFloats(const std::vector<float>& values, int type, int components, bool with_min_max) {
    std::vector<unsigned char>& data = model_->buffers[0].data;
    const size_t offset = data.size();  // floats only: offsets stay 4-byte aligned
    data.resize(offset + values.size() * sizeof(float));
    std::memcpy(data.data() + offset, values.data(), values.size() * sizeof(float));

    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = values.size() * sizeof(float);
    model_->bufferViews.push_back(view);

    tinygltf::Accessor accessor;
    accessor.bufferView = static_cast<int>(model_->bufferViews.size()) - 1;
    accessor.byteOffset = 0;
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.type = type;
    accessor.count = values.size() / components;
    if (with_min_max) {
      accessor.minValues.assign(components, std::numeric_limits<double>::infinity());
      accessor.maxValues.assign(components, -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        const int c = static_cast<int>(i % components);
        accessor.minValues[c] = std::min<double>(accessor.minValues[c], values[i]);
        accessor.maxValues[c] = std::max<double>(accessor.maxValues[c], values[i]);
      }
    }
    model_->accessors.push_back(accessor);
    return static_cast<int>(model_->accessors.size()) - 1;
  }

 private:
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
