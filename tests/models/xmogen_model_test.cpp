// The trained model end to end (models/xmogen_model.h): a tiny model trained through every stage
// of the pipeline on the test zoo, then generation, editing and transitions through the same
// object the CLI and the studio use.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/clip_edit.h"
#include "core/feature_stats.h"
#include "core/motion_features.h"
#include "core/sha256.h"
#include "core/skeleton.h"
#include "core/species_condition.h"
#include "models/bundle.h"
#include "models/stage_training.h"
#include "models/tensor_file.h"
#include "models/xmogen_model.h"
#include "tests/models/ae_test_zoo.h"

namespace fs = std::filesystem;

namespace xmogen {
namespace {

// Trained once per build of this test binary (about a minute on one core): textenc, cgae, ae,
// mcm, gen with enough steps that the text condition is learned. CTest runs every test case in a
// process of its own, so the bundle is kept next to the binary, in a folder named after the
// binary's modification time (a rebuild trains afresh; older folders are removed), and a file lock
// makes parallel test processes wait for the first one's training instead of repeating it.
struct TinyModel {
  fs::path bundle;
  std::shared_ptr<XMoGenModel> model;
  TinyModel() {
    const fs::path exe = fs::read_symlink("/proc/self/exe");
    const std::string stamp = std::to_string(fs::last_write_time(exe).time_since_epoch().count());
    const fs::path fixtures = exe.parent_path() / "fixtures";
    const fs::path dir = fixtures / ("tiny_model_" + stamp);
    fs::create_directories(dir);
    bundle = dir / "bundle";
    const int lock = ::open((dir / "lock").c_str(), O_CREAT | O_RDWR, 0644);
    REQUIRE(lock >= 0);
    ::flock(lock, LOCK_EX);
    if (!fs::exists(bundle / "manifest.json")) {
      for (const auto& e : fs::directory_iterator(fixtures))
        if (e.path() != dir) fs::remove_all(e.path());
      const Dataset& zoo = test::aeTestZoo();
      for (const auto& [stage, steps] : std::vector<std::pair<std::string, int>>{
               {"textenc", 150}, {"cgae", 60}, {"ae", 1500}, {"mcm", 100}, {"gen", 800}}) {
        StageRunOptions o;
        o.stage = stage;
        o.data = zoo.dir();
        o.config = "tiny";
        o.bundle = bundle;
        o.steps = steps;
        o.threads = 1;
        o.seed = 3;
        trainStage(o);  // each stage rewrites the bundle atomically
      }
    }
    ::flock(lock, LOCK_UN);
    ::close(lock);
    model = XMoGenModel::open(bundle, "tiny");
  }
};

const TinyModel& tinyModel() {
  static TinyModel m;
  return m;
}

double maxBoneError(const MotionClip& clip, const BoneLengths& bones) {
  double worst = 0;
  for (int t = 0; t < clip.frames; ++t) {
    const auto f = clip.frame(t);
    const BoneLengths b = boneLengthsOf(f.data());
    for (int j = 0; j < kNumBones; ++j) worst = std::max(worst, std::abs(b[j] - bones[j]));
  }
  return worst;
}

bool sameBytes(const MotionClip& a, const MotionClip& b) {
  return a.frames == b.frames &&
         std::memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(float)) == 0;
}

GenerationSettings quiet(const XMoGenModel& model) {
  GenerationSettings s = model.defaultSettings();
  s.foot_cleanup = false;
  return s;
}

// What a clip does, independent of when: mean and spread over time of each normalised feature.
std::vector<double> motionSummary(const MotionClip& clip, const FeatureStats& stats) {
  MotionFeatures f = encodeFeatures(clip);
  stats.normalize(f);
  std::vector<double> out(2 * kFeatureDim, 0.0);
  for (int c = 0; c < kFeatureDim; ++c) {
    double sum = 0, sum_sq = 0;
    for (int r = 0; r < f.rows; ++r) {
      sum += f.at(r, c);
      sum_sq += double(f.at(r, c)) * f.at(r, c);
    }
    const double mean = sum / f.rows;
    out[c] = mean;
    out[kFeatureDim + c] = std::sqrt(std::max(0.0, sum_sq / f.rows - mean * mean));
  }
  return out;
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("model: same seed same bytes, frames and bone lengths as asked, seen and unseen species",
          "[model]") {
  const XMoGenModel& model = *tinyModel().model;
  const GenerationSettings settings = model.defaultSettings();
  std::vector<MotionRequest> requests(3);
  requests[0] = {"a person walks forward", "human_adult_man", 64, 7, 0};
  requests[1] = {"the giraffe trots", "giraffe", 48, 8, 0};
  requests[2] = {"an okapi walks", "okapi", 0, 9, 0};  // never trained on; length predicted
  const auto first = model.generate(requests, settings);
  const auto again = model.generate(requests, settings);
  REQUIRE(first.size() == 3);
  for (size_t i = 0; i < first.size(); ++i) {
    INFO(requests[i].species);
    CHECK(sameBytes(first[i].clip, again[i].clip));
    for (float v : first[i].clip.xyz) REQUIRE(std::isfinite(v));
    // The skeleton the user asked for, exactly, in every frame (foot cleanup keeps lengths).
    CHECK(maxBoneError(first[i].clip, first[i].bones) < 1e-4);
    const GeneratedMotion skeleton = model.skeletonFor(requests[i].species);
    CHECK(maxBoneError(first[i].clip, skeleton.bones) < 1e-4);
  }
  CHECK(first[0].clip.frames == 64);
  CHECK(first[1].clip.frames == 48);
  CHECK(first[2].clip.frames >= model.minFrames());
  CHECK(first[2].clip.frames <= model.maxFrames());
  CHECK(first[0].plan == BodyPlan::kBiped);
  CHECK(first[2].plan == BodyPlan::kQuadruped);
  CHECK(first[2].resolved_as == "okapi");

  // Bones given with the request (an animator's rig): the motion is on them, not on the CGAE's.
  MotionRequest rig = requests[1];
  rig.bones = model.skeletonFor("giraffe").bones;
  for (int i = 0; i < kNumBones; ++i) (*rig.bones)[i] *= i + 1 == kNeck ? 0.5 : 0.8;
  const auto on_rig = model.generate({rig}, settings);
  CHECK(maxBoneError(on_rig[0].clip, *rig.bones) < 1e-4);
  CHECK(on_rig[0].bones == *rig.bones);
  CHECK(on_rig[0].plan == BodyPlan::kQuadruped);
  CHECK(on_rig[0].resolved_as == "giraffe");

  // Another seed, another motion; a request in a batch equals the same request alone.
  std::vector<MotionRequest> other{requests[0]};
  other[0].seed = 8;
  CHECK_FALSE(sameBytes(model.generate(other, settings)[0].clip, first[0].clip));
  const auto alone = model.generate({requests[1]}, settings);
  double diff = 0;
  for (size_t k = 0; k < alone[0].clip.xyz.size(); ++k)
    diff = std::max(diff, double(std::abs(alone[0].clip.xyz[k] - first[1].clip.xyz[k])));
  CHECK(diff < 1e-3);
}

TEST_CASE("model: the live preview fills in tokens and ends at the generated motion", "[model]") {
  const XMoGenModel& model = *tinyModel().model;
  GenerationSettings settings = model.defaultSettings();
  settings.foot_cleanup = false;  // the last preview is then the result itself
  std::vector<MotionRequest> requests{{"a person walks forward", "human_adult_man", 48, 7, 0}};
  std::vector<MotionClip> previews;
  std::vector<int> iterations;
  const auto result =
      model.generate(requests, settings, {}, nullptr, [&](int i, int n, const MotionClip& partial) {
        previews.push_back(partial);
        iterations.push_back(i);
        CHECK(n == settings.sampler.iterations);
      });
  REQUIRE(previews.size() == static_cast<size_t>(settings.sampler.iterations));
  CHECK(iterations.front() == 1);
  CHECK(iterations.back() == settings.sampler.iterations);
  for (const MotionClip& p : previews) {
    CHECK(p.frames == 48);
    for (float v : p.xyz) REQUIRE(std::isfinite(v));
  }
  CHECK(sameBytes(previews.back(), result[0].clip));
  // Early iterations have tokens still masked: their preview differs from the result.
  CHECK_FALSE(sameBytes(previews.front(), result[0].clip));
}

TEST_CASE("model: bad requests and bundles are refused with what was expected", "[model]") {
  const TinyModel& tiny = tinyModel();
  const XMoGenModel& model = *tiny.model;
  const GenerationSettings settings = model.defaultSettings();
  auto refusal = [&](MotionRequest r) -> std::string {
    try {
      model.generate({r}, settings);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  using Catch::Matchers::Contains;
  CHECK_THAT(refusal({"", "human", 40, 0, 0}), Contains("empty"));
  CHECK_THAT(refusal({"   \t ", "human", 40, 0, 0}), Contains("empty"));
  CHECK_THAT(refusal({std::string(10000, 'a'), "human", 40, 0, 0}), Contains("10000"));
  CHECK_THAT(refusal({"a dog \xff walks", "dog_labrador", 40, 0, 0}), Contains("UTF-8"));
  CHECK_THAT(refusal({"walks", "human", 4000, 0, 0}), Contains("outside the range"));
  CHECK_THAT(refusal({"walks", "human", 2, 0, 0}), Contains("outside the range"));
  CHECK_THROWS_AS(model.generate({{"walks", "blorptwig", 40, 0, 0}}, settings), UnknownSpeciesName);
  MotionRequest bad_bones{"walks", "human", 40, 0, 0};
  bad_bones.bones = model.skeletonFor("human").bones;
  (*bad_bones.bones)[kLeftAnkle - 1] = std::nan("");
  CHECK_THAT(refusal(bad_bones), Contains("bones: bones[6] (left_ankle) is nan"));
  bad_bones.bones = model.skeletonFor("human").bones;
  bad_bones.individual_temperature = 0.5;
  CHECK_THAT(refusal(bad_bones), Contains("expected one of them"));

  CHECK_THROWS_WITH(XMoGenModel::open(tiny.bundle, "default"),
                    Contains("trained with config 'tiny'"));
  CHECK_THROWS_WITH(XMoGenModel::open(tiny.bundle.string() + "-missing"),
                    Contains("does not exist"));
  // A changed byte in the generator's weights: the hash check names the file.
  const fs::path copy = tiny.bundle.string() + "-damaged";
  fs::remove_all(copy);
  fs::copy(tiny.bundle, copy);
  {
    std::fstream f(copy / "gen.safetensors", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-3, std::ios::end);
    f.put('\x7f');
  }
  CHECK_THROWS_WITH(XMoGenModel::open(copy), Contains("gen.safetensors"));
  fs::remove_all(copy);
}

// The last line of defence (requireFinite in models/xmogen_model.cpp): settings in their ranges
// can still meet weights that overflow. A decoder whose output bias is NaN (the hashes made to
// match, as a bundle trained into overflow would have them) must give an error naming what to
// try, never a motion of NaN for an exporter to write.
TEST_CASE("model: a decoder that overflows is refused, never returned as a motion of NaN",
          "[model]") {
  const TinyModel& tiny = tinyModel();
  const fs::path copy = tiny.bundle.string() + "-overflowing";
  fs::remove_all(copy);
  fs::copy(tiny.bundle, copy);
  TensorMap ae = Bundle::open(tiny.bundle).tensors("ae");
  bool poisoned = false;
  for (auto& [name, t] : ae)
    if (name.rfind("decoder.", 0) == 0 && name.size() > 5 &&
        name.compare(name.size() - 5, 5, ".bias") == 0) {
      t = torch::full_like(t, std::nan(""));
      poisoned = true;
    }
  REQUIRE(poisoned);
  saveTensors(copy / "ae.safetensors", ae);
  {
    nlohmann::json manifest = nlohmann::json::parse(readFile(copy / "manifest.json"));
    const std::string bytes = readFile(copy / "ae.safetensors");
    manifest["files"]["ae.safetensors"]["sha256"] = sha256Hex(bytes);
    manifest["files"]["ae.safetensors"]["bytes"] = bytes.size();
    writeFileAtomically(copy / "manifest.json", manifest.dump(2));
  }
  const auto model = XMoGenModel::open(copy, "tiny");
  const GenerationSettings settings = model->defaultSettings();
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(model->generate({{"a person walks", "human", 40, 0, 0}}, settings),
                    Contains("non-finite joint position") && Contains("guidance"));
  fs::remove_all(copy);
}

TEST_CASE("model: edit regenerates the mask only, frames outside it are bit-identical", "[model]") {
  const XMoGenModel& model = *tinyModel().model;
  const Dataset& zoo = test::aeTestZoo();
  const std::string id = zoo.split("train").front();
  const MotionClip clip = zoo.readClip(id);
  std::string species;
  for (const ClipMeta& c : zoo.clips())
    if (c.id == id) species = c.species;
  const MotionClip source = clipFrames(clip, {0, std::min(clip.frames, 80) - 1});
  const FrameRange mask{20, 43};
  const GeneratedMotion edited =
      model.edit(source, species, mask, "it jumps in place", 5, model.defaultSettings());
  REQUIRE(edited.clip.frames == source.frames);
  // The regenerated frames are not grounded: a vertical shift would open a step at the edges.
  CHECK(edited.cleanup.ground_shift_m == 0);
  const size_t per_frame = kNumJoints * 3;
  for (int t = 0; t < source.frames; ++t) {
    const bool inside = t >= mask.first && t <= mask.last;
    const bool same = std::memcmp(&edited.clip.xyz[t * per_frame], &source.xyz[t * per_frame],
                                  per_frame * sizeof(float)) == 0;
    INFO("frame " << t);
    if (!inside) CHECK(same);
  }
  // Something inside did change, and the root does not jump at the mask's edges.
  CHECK_FALSE(sameBytes(edited.clip, source));
  auto rootStep = [](const MotionClip& c, int t) {
    const Vec3 a = c.joint(t, kPelvis), b = c.joint(t + 1, kPelvis);
    return std::hypot(b.x - a.x, b.z - a.z);
  };
  double fastest = 0;  // the clip's own fastest root step, metres per frame
  for (int t = 0; t + 1 < source.frames; ++t) fastest = std::max(fastest, rootStep(source, t));
  INFO("fastest root step of the source " << fastest);
  CHECK(rootStep(edited.clip, mask.first - 1) < 1.5 * fastest + 0.05);
  CHECK(rootStep(edited.clip, mask.last) < 1.5 * fastest + 0.05);
  // The mask must contain a frame that can be regenerated.
  CHECK_THROWS_AS(model.edit(source, species, {0, 0}, "jumps", 5, model.defaultSettings()),
                  std::invalid_argument);
  CHECK_THROWS_AS(
      model.edit(source, species, {10, source.frames}, "jumps", 5, model.defaultSettings()),
      std::invalid_argument);
}

TEST_CASE("model: transition keeps A, moves B rigidly and eases bone lengths from A's to B's",
          "[model]") {
  const XMoGenModel& model = *tinyModel().model;
  const GenerationSettings settings = quiet(model);
  const int len_a = model.minFrames() + 5, len_b = model.minFrames() + 10;
  const MotionClip a =
      model.generate({{"a person walks forward", "human_adult_man", len_a, 1, 0}}, settings)[0]
          .clip;
  const MotionClip b = model.generate({{"a horse trots", "horse", len_b, 2, 0}}, settings)[0].clip;
  const GeneratedMotion joined =
      model.transition(a, "human_adult_man", b, "horse", 10, "", 4, settings);
  // A's frames 0..fa (fa = 4 tokens), 12 bridge frames (10 rounded up to tokens), B's 1..fb.
  const int fa = (a.frames - 1) / 4 * 4, fb = (b.frames - 1) / 4 * 4, fk = 12;
  REQUIRE(joined.clip.frames == fa + 1 + fk + fb);
  CHECK(std::memcmp(joined.clip.xyz.data(), a.xyz.data(),
                    size_t(fa + 1) * kNumJoints * 3 * sizeof(float)) == 0);
  // B's part is B moved rigidly on the ground: its pairwise joint distances are B's.
  double worst = 0;
  for (int t = 1; t <= fb; t += 5)
    for (int j = 0; j < kNumJoints; j += 3) {
      const int u = fa + 1 + fk + t - 1;
      const Vec3 p = joined.clip.joint(u, j) - joined.clip.joint(u, 0);
      const Vec3 q = b.joint(t, j) - b.joint(t, 0);
      worst = std::max(worst,
                       std::abs(std::hypot(p.x, p.z) - std::hypot(q.x, q.z)) + std::abs(p.y - q.y));
    }
  CHECK(worst < 1e-4);
  // Bridge bones go from the person's to the horse's.
  const auto first_bridge = joined.clip.frame(fa + 1), last_bridge = joined.clip.frame(fa + fk);
  const BoneLengths start = boneLengthsOf(first_bridge.data()),
                    end = boneLengthsOf(last_bridge.data());
  const BoneLengths man = boneLengthsOf(a.frame(0).data()),
                    horse = boneLengthsOf(b.frame(0).data());
  double to_man = 0, to_horse = 0;
  for (int j = 0; j < kNumBones; ++j) {
    to_man += std::abs(start[j] - man[j]) - std::abs(start[j] - horse[j]);
    to_horse += std::abs(end[j] - horse[j]) - std::abs(end[j] - man[j]);
  }
  CHECK(to_man < 0);
  CHECK(to_horse < 0);
}

TEST_CASE(
    "model: a motion generated for a training caption is closer to its own clip than to "
    "clips of other actions",
    "[model]") {
  const XMoGenModel& model = *tinyModel().model;
  const Dataset& zoo = test::aeTestZoo();
  const FeatureStats stats = zoo.readStats();
  // Single-action train clips, at most two per (species, action), of lengths the model can
  // generate. Each generation is compared with clips of other actions BY THE SAME SPECIES, so
  // that the skeleton (which the T-pose token fixes) cannot make the difference.
  std::map<std::string, const ClipMeta*> meta;
  for (const ClipMeta& c : zoo.clips()) meta[c.id] = &c;
  std::map<std::string, int> per_action;  // "species/action"
  std::vector<const ClipMeta*> picked;
  for (const std::string& id : zoo.split("train")) {
    const ClipMeta& c = *meta.at(id);
    if (c.actions.size() != 1 || c.frames - 1 > model.maxFrames() ||
        c.frames - 1 < model.minFrames() || per_action[c.species + "/" + c.actions[0]] >= 2)
      continue;
    ++per_action[c.species + "/" + c.actions[0]];
    picked.push_back(&c);
  }
  REQUIRE(per_action.size() >= 8);
  std::vector<MotionRequest> requests;
  std::vector<std::vector<double>> truth;
  for (const ClipMeta* c : picked) {
    requests.push_back(
        {zoo.readCaptions(c->id).front().text, c->species, (c->frames - 1) / 4 * 4, 11, 0});
    truth.push_back(motionSummary(zoo.readClip(c->id), stats));
  }
  GenerationSettings settings = quiet(model);
  const auto generated = model.generate(requests, settings);
  int closer = 0, compared = 0;
  double own_sum = 0, other_sum = 0;
  for (size_t i = 0; i < picked.size(); ++i) {
    const std::vector<double> g = motionSummary(generated[i].clip, stats);
    const double own = distance(g, truth[i]);
    double others = 0;
    int n = 0;
    for (size_t k = 0; k < picked.size(); ++k)
      if (picked[k]->species == picked[i]->species &&
          picked[k]->actions[0] != picked[i]->actions[0]) {
        others += distance(g, truth[k]);
        ++n;
      }
    if (n == 0) continue;
    others /= n;
    ++compared;
    closer += own < others;
    own_sum += own;
    other_sum += others;
    UNSCOPED_INFO(picked[i]->actions[0] << " '" << requests[i].prompt << "': own " << own
                                        << ", other actions " << others);
  }
  REQUIRE(compared >= 8);
  const double share = double(closer) / compared;
  UNSCOPED_INFO("closer for " << closer << " of " << compared << "; mean own " << own_sum / compared
                              << ", other " << other_sum / compared);
  CHECK(share >= 0.75);
  CHECK(own_sum < 0.8 * other_sum);
}

}  // namespace xmogen
