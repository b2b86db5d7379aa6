#include "core/zoo_dataset.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/dataset_writer.h"
#include "core/feature_stats.h"
#include "core/motion_features.h"
#include "core/rng.h"
#include "core/zoo.h"

namespace xmogen {

const std::vector<std::string> kDefaultUnseenSpecies{"okapi", "eurasian_lynx", "golden_jackal",
                                                     "reindeer", "american_black_bear"};

namespace {

constexpr int kTrain = kTrainSplit, kVal = kValSplit, kTest = kTestSplit,
              kTestUnseen = kTestUnseenSplit;

struct ClipResult {
  std::string meta_line;
  int frames = 0;
  int split = kTrain;
  FeatureMoments moments;  // train clips only
};

std::string clipId(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", i);
  return buf;
}

// Species of clip i: a human build with probability biped_share (when both plans are present),
// otherwise a quadruped, each uniformly; from its own random stream so it does not depend on
// other clips.
const Species& speciesForClip(const std::vector<const Species*>& bipeds,
                              const std::vector<const Species*>& quadrupeds, double biped_share,
                              uint64_t seed, int i) {
  Rng rng = Rng::forStream(seed ^ 0x5bd1e995u, static_cast<uint64_t>(i));
  const bool biped = quadrupeds.empty() || (!bipeds.empty() && rng.uniform() < biped_share);
  const auto& pool = biped ? bipeds : quadrupeds;
  return *pool[rng.below(static_cast<int>(pool.size()))];
}

// Seen-species clips: 80% train, 10% val, 10% test, from the clip's own stream.
int splitForClip(bool unseen, uint64_t seed, int i) {
  if (unseen) return kTestUnseen;
  Rng rng = Rng::forStream(seed ^ 0x27d4eb2fu, static_cast<uint64_t>(i));
  const double u = rng.uniform();
  return u < 0.8 ? kTrain : (u < 0.9 ? kVal : kTest);
}

std::vector<Caption> wholeClipCaptions(const std::vector<std::string>& captions) {
  std::vector<Caption> out;
  for (const std::string& c : captions) out.push_back({c, 0, 0});
  return out;
}

}  // namespace

ZooDatasetSummary writeZooDataset(const ZooDatasetOptions& opt, const SpeciesTable& table) {
  const auto start_time = std::chrono::steady_clock::now();
  if (opt.clips < 1) throw std::runtime_error("--clips must be at least 1");
  if (opt.out.empty()) throw std::runtime_error("no output folder given");

  // Species set, validated with suggestions.
  std::vector<Species> chosen;
  if (opt.species.empty()) {
    chosen = table.all();
  } else {
    for (const std::string& id : opt.species) {
      const Species& s = table.at(id);
      if (std::none_of(chosen.begin(), chosen.end(), [&](const Species& c) { return c.id == id; }))
        chosen.push_back(s);
    }
  }
  std::vector<std::string> unseen;
  if (!opt.unseen.empty()) {
    for (const std::string& id : opt.unseen) {
      table.at(id);
      if (std::none_of(chosen.begin(), chosen.end(), [&](const Species& c) { return c.id == id; }))
        throw std::runtime_error("unseen species '" + id + "' is not among the chosen species");
      unseen.push_back(id);
    }
  } else {
    for (const std::string& id : kDefaultUnseenSpecies)
      if (std::any_of(chosen.begin(), chosen.end(), [&](const Species& c) { return c.id == id; }))
        unseen.push_back(id);
  }
  // A default hold-out that would swallow every chosen species keeps them all seen instead.
  if (opt.unseen.empty() && unseen.size() == chosen.size()) unseen.clear();
  std::vector<const Species*> bipeds, quadrupeds;
  for (const Species& s : chosen) (s.plan == BodyPlan::kBiped ? bipeds : quadrupeds).push_back(&s);

  // Built in a staging folder and renamed into place by commit() (core/dataset_writer.h).
  DatasetWriter writer(opt.out, opt.force);

  std::vector<ClipResult> results(opt.clips);
  std::atomic<int> next{0}, done{0};
  std::mutex error_mutex;
  std::string first_error;
  auto worker = [&] {
    for (int i = next++; i < opt.clips; i = next++) {
      try {
        const Species& s = speciesForClip(bipeds, quadrupeds, opt.biped_share, opt.seed, i);
        const ZooClip clip = makeZooClip(s, opt.seed, static_cast<uint64_t>(i));
        const std::string id = clipId(i);
        writer.writeJoints(id, clip.motion);
        writer.writeCaptions(id, wholeClipCaptions(clip.captions));
        ClipResult& r = results[i];
        r.frames = clip.motion.frames;
        const bool is_unseen = std::find(unseen.begin(), unseen.end(), s.id) != unseen.end();
        r.split = splitForClip(is_unseen, opt.seed, i);
        if (r.split == kTrain) r.moments.add(encodeFeatures(clip.motion));
        nlohmann::json actions = nlohmann::json::array();
        for (const ActionSpec& a : clip.actions) actions.push_back(std::string(actionName(a.kind)));
        const nlohmann::json meta{
            {"id", id},    {"species", s.id},    {"source", "zoo"}, {"frames", clip.motion.frames},
            {"fps", kFps}, {"actions", actions}, {"seed", opt.seed}};
        r.meta_line = meta.dump();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (first_error.empty()) first_error = "clip " + std::to_string(i) + ": " + e.what();
        next = opt.clips;  // stop the other workers early
      }
      const int d = ++done;
      if (opt.progress) opt.progress(d, opt.clips);
    }
  };
  const int jobs =
      std::max(1, opt.jobs > 0 ? opt.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<std::thread> threads;
  for (int k = 1; k < jobs; ++k) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (!first_error.empty()) throw std::runtime_error(first_error);

  // Everything below is written in clip order, so the files are identical for any job count.
  ZooDatasetSummary summary;
  summary.clips = opt.clips;
  summary.unseen = unseen;
  std::vector<std::string> meta;
  std::array<std::vector<std::string>, 4> splits;
  FeatureMoments train;
  for (int i = 0; i < opt.clips; ++i) {
    const ClipResult& r = results[i];
    meta.push_back(r.meta_line);
    splits[r.split].push_back(clipId(i));
    ++summary.split_sizes[r.split];
    summary.frames += r.frames;
    train.merge(r.moments);
  }
  if (train.rows < 2)
    throw std::runtime_error("the train split is empty; generate more clips (--clips)");
  writer.commit(meta, splits, SpeciesTable(chosen), FeatureStats::fromMoments(train));
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return summary;
}

}  // namespace xmogen
