#include "models/motion_data.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "core/motion_features.h"
#include "core/motion_metrics.h"

namespace xmogen {

namespace {

torch::Tensor featuresTensor(const MotionFeatures& f) {
  return torch::from_blob(const_cast<float*>(f.values.data()), {f.rows, kFeatureDim},
                          torch::kFloat32)
      .clone();
}

torch::Tensor bonesTensor(const BoneLengths& b) {
  torch::Tensor t = torch::empty({kNumBones}, torch::kFloat32);
  for (int j = 0; j < kNumBones; ++j) t[j] = static_cast<float>(b[j]);
  return t;
}

void checkWindow(int window_rows, const std::string& where) {
  if (window_rows <= 0 || window_rows % 4 != 0)
    throw std::runtime_error(where +
                             ": crop length must be a positive multiple of 4 rows (two "
                             "stride-2 stages), got " +
                             std::to_string(window_rows));
}

}  // namespace

torch::Generator makeGenerator(uint64_t seed) { return at::detail::createCPUGenerator(seed); }

namespace {

// The clip's skeleton for training: its species' reference bones when its own agree with them
// (kOwnBonesTolerance), else its own.
BoneLengths skeletonOf(const MotionClip& clip, const BoneLengths& reference) {
  const BoneLengths own = meanBoneLengths(clip);
  for (int b = 0; b < kNumBones; ++b)
    if (std::abs(own[b] - reference[b]) > kOwnBonesTolerance) return own;
  return reference;
}

}  // namespace

MotionData MotionData::load(const Dataset& dataset, const std::string& split,
                            const FeatureStats& stats) {
  MotionData d;
  d.stats_ = stats;
  d.where_ = "dataset " + dataset.dir().string() + " split " + split;
  const std::vector<std::string>& ids = dataset.split(split);
  if (ids.empty())
    throw std::runtime_error(d.where_ + ": expected at least one clip, the split is empty");
  std::map<std::string, const ClipMeta*> meta;
  for (const ClipMeta& m : dataset.clips()) meta[m.id] = &m;
  std::set<std::string> species;
  for (const std::string& id : ids) {
    auto it = meta.find(id);
    if (it == meta.end())
      throw std::runtime_error(d.where_ + ": clip '" + id + "' is listed but not in meta.jsonl");
    const MotionClip clip = dataset.readClip(id);
    MotionFeatures f;
    try {
      f = encodeFeatures(clip);
    } catch (const std::invalid_argument& e) {  // a clip too short (datasets of older imports)
      throw std::runtime_error(d.where_ + ": clip '" + id + "': " + e.what());
    }
    stats.normalize(f);
    MotionItem item;
    item.id = id;
    item.species = it->second->species;
    item.features = featuresTensor(f);
    item.bones = bonesTensor(skeletonOf(clip, dataset.species().at(item.species).bones));
    item.captions = dataset.readCaptions(id);
    species.insert(item.species);
    d.items_.push_back(std::move(item));
  }
  d.species_ids_.assign(species.begin(), species.end());
  for (MotionItem& item : d.items_)
    item.species_index = static_cast<int>(
        std::lower_bound(d.species_ids_.begin(), d.species_ids_.end(), item.species) -
        d.species_ids_.begin());
  return d;
}

int MotionData::clipsWithRows(int rows) const {
  return static_cast<int>(std::count_if(items_.begin(), items_.end(),
                                        [&](const MotionItem& m) { return m.rows() >= rows; }));
}

Batch MotionData::sampleBatch(int batch, int window_rows, torch::Generator& generator) const {
  checkWindow(window_rows, where_);
  if (batch <= 0)
    throw std::runtime_error(where_ + ": batch size must be positive, got " +
                             std::to_string(batch));
  std::vector<int> eligible;
  for (size_t i = 0; i < items_.size(); ++i)
    if (items_[i].rows() >= window_rows) eligible.push_back(static_cast<int>(i));
  if (eligible.empty())
    throw std::runtime_error(where_ + ": expected clips of at least " +
                             std::to_string(window_rows) + " feature rows, none is that long");
  // All draws come from one generator in a fixed order: clip, start, caption per crop.
  const torch::Tensor u = torch::rand({batch, 3}, generator, torch::kFloat64);
  const auto ua = u.accessor<double, 2>();
  Batch b;
  std::vector<torch::Tensor> crops, bones;
  std::vector<int64_t> species;
  for (int k = 0; k < batch; ++k) {
    const int n = static_cast<int>(eligible.size());
    const int clip = eligible[std::min(n - 1, static_cast<int>(ua[k][0] * n))];
    const MotionItem& item = items_[clip];
    const int starts = item.rows() - window_rows + 1;
    const int start = std::min(starts - 1, static_cast<int>(ua[k][1] * starts));
    const int captions = static_cast<int>(item.captions.size());
    b.clips.push_back(clip);
    b.starts.push_back(start);
    b.captions.push_back(
        captions == 0 ? -1 : std::min(captions - 1, static_cast<int>(ua[k][2] * captions)));
    crops.push_back(item.features.narrow(0, start, window_rows));
    bones.push_back(item.bones);
    species.push_back(item.species_index);
  }
  b.features = torch::stack(crops);
  b.bones = torch::stack(bones);
  b.species = torch::tensor(species, torch::kInt64);
  return b;
}

Batch MotionData::wholeClip(size_t i) const {
  const MotionItem& item = items_.at(i);
  const int rows = item.rows() / 4 * 4;
  if (rows == 0)
    throw std::runtime_error(where_ + ": clip '" + item.id + "' has " +
                             std::to_string(item.rows()) + " feature rows, expected at least 4");
  return leadingCrops({static_cast<int>(i)}, rows);
}

Batch MotionData::leadingCrops(const std::vector<int>& clips, int window_rows) const {
  checkWindow(window_rows, where_);
  Batch b;
  std::vector<torch::Tensor> crops, bones;
  std::vector<int64_t> species;
  for (int clip : clips) {
    const MotionItem& item = items_.at(clip);
    if (item.rows() < window_rows)
      throw std::runtime_error(where_ + ": clip '" + item.id + "' has " +
                               std::to_string(item.rows()) + " feature rows, expected at least " +
                               std::to_string(window_rows));
    b.clips.push_back(clip);
    b.starts.push_back(0);
    b.captions.push_back(item.captions.empty() ? -1 : 0);
    crops.push_back(item.features.narrow(0, 0, window_rows));
    bones.push_back(item.bones);
    species.push_back(item.species_index);
  }
  b.features = torch::stack(crops);
  b.bones = torch::stack(bones);
  b.species = torch::tensor(species, torch::kInt64);
  return b;
}

}  // namespace xmogen
