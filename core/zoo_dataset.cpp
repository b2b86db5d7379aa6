#include "core/zoo_dataset.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/dataset.h"
#include "core/feature_stats.h"
#include "core/motion_features.h"
#include "core/rng.h"
#include "core/zoo.h"

namespace xmogen {

const std::vector<std::string> kDefaultUnseenSpecies{"okapi", "eurasian_lynx", "golden_jackal",
                                                     "reindeer", "american_black_bear"};

namespace {

namespace fs = std::filesystem;

enum SplitIndex { kTrain = 0, kVal = 1, kTest = 2, kTestUnseen = 3 };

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

std::string writeCaptions(const std::vector<std::string>& captions) {
  std::string out;
  for (const std::string& c : captions) out += formatCaptionLine({c, 0, 0}) + "\n";
  return out;
}

// A killed run leaves OUT.partial-PID behind; remove those whose process is gone.
void removeStalePartials(const fs::path& out) {
  const std::string prefix = out.filename().string() + ".partial-";
  std::error_code ec;
  if (!fs::is_directory(out.parent_path(), ec)) return;
  for (const auto& e : fs::directory_iterator(out.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      fs::remove_all(e.path(), ec);
  }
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

  // Build in a temporary sibling folder.
  const fs::path out = fs::absolute(opt.out).lexically_normal();
  if (fs::exists(out) && !opt.force)
    throw std::runtime_error(out.string() + ": already exists (pass --force to replace it)");
  const fs::path tmp = out.parent_path() / (out.filename().string() + ".partial-" +
                                            std::to_string(static_cast<long>(::getpid())));
  removeStalePartials(out);
  fs::remove_all(tmp);
  fs::create_directories(tmp / "joints");
  fs::create_directories(tmp / "texts");
  fs::create_directories(tmp / "splits");

  try {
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
          writeClipNpy(tmp / "joints" / (id + ".npy"), clip.motion);
          writeFileAtomically(tmp / "texts" / (id + ".txt"), writeCaptions(clip.captions));
          ClipResult& r = results[i];
          r.frames = clip.motion.frames;
          const bool is_unseen = std::find(unseen.begin(), unseen.end(), s.id) != unseen.end();
          r.split = splitForClip(is_unseen, opt.seed, i);
          if (r.split == kTrain) r.moments.add(encodeFeatures(clip.motion));
          nlohmann::json actions = nlohmann::json::array();
          for (const ActionSpec& a : clip.actions)
            actions.push_back(std::string(actionName(a.kind)));
          const nlohmann::json meta{{"id", id},        {"species", s.id},
                                    {"source", "zoo"}, {"frames", clip.motion.frames},
                                    {"fps", kFps},     {"actions", actions},
                                    {"seed", opt.seed}};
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
    const int jobs = std::max(
        1, opt.jobs > 0 ? opt.jobs : static_cast<int>(std::thread::hardware_concurrency()));
    std::vector<std::thread> threads;
    for (int k = 1; k < jobs; ++k) threads.emplace_back(worker);
    worker();
    for (std::thread& t : threads) t.join();
    if (!first_error.empty()) throw std::runtime_error(first_error);

    // Everything below is written in clip order, so the files are identical for any job count.
    ZooDatasetSummary summary;
    summary.clips = opt.clips;
    summary.unseen = unseen;
    std::string meta;
    std::string split_text[4];
    FeatureMoments train;
    for (int i = 0; i < opt.clips; ++i) {
      const ClipResult& r = results[i];
      meta += r.meta_line + "\n";
      split_text[r.split] += clipId(i) + "\n";
      ++summary.split_sizes[r.split];
      summary.frames += r.frames;
      train.merge(r.moments);
    }
    writeFileAtomically(tmp / "meta.jsonl", meta);
    for (int k = 0; k < 4; ++k)
      writeFileAtomically(tmp / "splits" / (std::string(kSplitNames[k]) + ".txt"), split_text[k]);
    SpeciesTable(chosen).save(tmp / "species.json");
    if (train.rows < 2)
      throw std::runtime_error("the train split is empty; generate more clips (--clips)");
    FeatureStats::fromMoments(train).save(tmp / "stats");

    // Swap into place; an old dataset is only removed once the new one is there.
    if (fs::exists(out)) {
      const fs::path old = out.parent_path() / (out.filename().string() + ".old-" +
                                                std::to_string(static_cast<long>(::getpid())));
      fs::rename(out, old);
      fs::rename(tmp, out);
      fs::remove_all(old);
    } else {
      fs::rename(tmp, out);
    }
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    return summary;
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace xmogen
