// AniMo4D importer: 30-joint animal rigs (T, 30, 3) with `species#gender#caption#tokens#start#end`
// text lines. The joint table is AniMo's data_generation/json2npy/utils/config.yaml (0-based).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "core/clip_normalize.h"
#include "core/dataset_import.h"
#include "core/import_session.h"
#include "core/median.h"
#include "core/npy.h"
#include "core/utf8_text.h"

namespace xmogen {

namespace fs = std::filesystem;

namespace {

enum Animo : int {
  kARoot = 0,
  kAChest,
  kANeck1,
  kAHead,
  kAJaw,
  kAEyeL,
  kAEyeR,
  kAClavicleL,
  kAClavicleR,
  kATail1,
  kAAnus,
  kATail2,
  kAFrontUprL,
  kAFrontLwrL,
  kAFrontFootL,
  kAFrontTwistL,
  kAFrontUprR,
  kAFrontLwrR,
  kAFrontFootR,
  kAFrontTwistR,
  kARearUprL,
  kARearLwrL,
  kARearFootL,
  kARearLwrTwistL,
  kARearUprTwistL,
  kARearUprR,
  kARearLwrR,
  kARearFootR,
  kARearLwrTwistR,
  kARearUprTwistR
};

struct AnimoTexts {
  std::string species;  // from the first line
  std::vector<Caption> captions;
};

AnimoTexts readAnimoTexts(const fs::path& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path.string() +
                             ": cannot open for reading (every AniMo4D "
                             "clip needs a text file naming its species)");
  AnimoTexts t;
  std::string line;
  int n = 0, species_line = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) dropUtf8Bom(&line);
    if (line.empty() || line == "\r") continue;
    const std::string where = path.string() + ":" + std::to_string(n);
    AnimoTextLine a = parseAnimoTextLine(line, where);
    if (t.species.empty()) {
      t.species = a.species;
      species_line = n;
    } else if (speciesIdFromName(a.species) != speciesIdFromName(t.species)) {
      throw std::runtime_error(where + ": species '" + a.species + "' differs from '" + t.species +
                               "' on line " + std::to_string(species_line) +
                               " (one clip shows one species)");
    }
    t.captions.push_back(a.caption);
  }
  if (t.species.empty()) throw std::runtime_error(path.string() + ": no caption lines");
  return t;
}

double hindLeg(const Vec3* p) {
  return 0.5 * ((p[kARearLwrL] - p[kARearUprL]).norm() + (p[kARearFootL] - p[kARearLwrL]).norm() +
                (p[kARearLwrR] - p[kARearUprR]).norm() + (p[kARearFootR] - p[kARearLwrR]).norm());
}

}  // namespace

std::array<Vec3, kNumJoints> animoToSkeleton(const Vec3* a) {
  std::array<Vec3, kNumJoints> p;
  p[kPelvis] = a[kARoot];
  p[kSpine1] = lerp(a[kARoot], a[kAChest], 1.0 / 3);
  p[kSpine2] = lerp(a[kARoot], a[kAChest], 2.0 / 3);
  p[kSpine3] = a[kAChest];
  p[kNeck] = a[kANeck1];
  p[kHead] = a[kAHead];  // jaw and eyes have no joint of ours
  p[kLeftCollar] = a[kAClavicleL];
  p[kRightCollar] = a[kAClavicleR];
  p[kLeftShoulder] = a[kAFrontUprL];
  p[kRightShoulder] = a[kAFrontUprR];
  p[kLeftElbow] = a[kAFrontLwrL];
  p[kRightElbow] = a[kAFrontLwrR];
  // Our elbow -> fore foot is forearm and foot as one segment; the twist joint lies on it.
  p[kLeftWrist] = a[kAFrontFootL];
  p[kRightWrist] = a[kAFrontFootR];
  p[kLeftHip] = a[kARearUprL];
  p[kRightHip] = a[kARearUprR];
  p[kLeftKnee] = a[kARearLwrL];
  p[kRightKnee] = a[kARearLwrR];
  p[kLeftAnkle] = a[kARearFootL];
  p[kRightAnkle] = a[kARearFootR];
  p[kLeftFoot] = a[kARearFootL];  // placed by animoClipToSkeleton
  p[kRightFoot] = a[kARearFootR];
  p[kTail1] = a[kATail1];
  p[kTail2] = a[kATail2];
  p[kTail3] = a[kATail2] + (a[kATail2] - a[kATail1]);  // AniMo has two tail joints
  return p;
}

std::vector<std::vector<Vec3>> animoClipToSkeleton(const std::vector<std::vector<Vec3>>& animo) {
  std::vector<std::vector<Vec3>> out(animo.size());
  double top_root = -std::numeric_limits<double>::infinity();
  double leg = 0;
  for (size_t t = 0; t < animo.size(); ++t) {
    const auto& a = animo[t];
    top_root = std::max(top_root, a[kARoot].y);
    leg = std::max(leg, hindLeg(a.data()));
    const auto p = animoToSkeleton(a.data());
    out[t].assign(p.begin(), p.end());
  }
  // Hock and fore-foot heights are measured in the standing frames only (root within 10% of the
  // leg of its highest): a clip that lies down or sits would otherwise bring the hocks to the
  // ground and shrink the foot.
  double floor_y = std::numeric_limits<double>::infinity();
  double hock_y = std::numeric_limits<double>::infinity();
  for (const auto& a : animo) {
    if (a[kARoot].y < top_root - 0.1 * leg) continue;
    floor_y = std::min({floor_y, a[kAFrontFootL].y, a[kAFrontFootR].y});
    hock_y = std::min({hock_y, a[kARearFootL].y, a[kARearFootR].y});
  }
  // The hind foot goes straight down from the hock (the metatarsus stands nearly vertical) by the
  // height the hocks keep over the fore feet's floor in stance, so both pairs of feet reach one
  // floor; a hock that never rises above it still gets a short foot (2% of the leg).
  const double foot = std::max(hock_y - floor_y, 0.02 * leg);
  for (auto& p : out) {
    p[kLeftFoot] = p[kLeftAnkle] - Vec3{0, foot, 0};
    p[kRightFoot] = p[kRightAnkle] - Vec3{0, foot, 0};
  }
  return out;
}

MotionClip importAnimoClip(const fs::path& npy, std::optional<double> metres_per_unit,
                           double source_fps, double expected_leg_m) {
  const NpyArray a = readNpy(npy);
  if (a.shape.size() != 3 || a.shape[0] < 1 || a.shape[1] != kAnimoJoints || a.shape[2] != 3)
    throw std::runtime_error(npy.string() + ": expected an AniMo4D array of shape (T, 30, 3)");
  std::vector<std::vector<Vec3>> raw(a.shape[0], std::vector<Vec3>(kAnimoJoints));
  for (int64_t t = 0; t < a.shape[0]; ++t)
    for (int j = 0; j < kAnimoJoints; ++j) {
      const double* v = &a.data[(t * kAnimoJoints + j) * 3];
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        throw std::runtime_error(npy.string() + ": frame " + std::to_string(t) + " joint " +
                                 std::to_string(j) + " is not finite");
      raw[t][j] = {v[0], v[1], v[2]};
    }
  // Up axis first (the hind foot is placed along it), from the mapped frames.
  std::vector<std::vector<Vec3>> mapped(raw.size());
  for (size_t t = 0; t < raw.size(); ++t) {
    const auto p = animoToSkeleton(raw[t].data());
    mapped[t].assign(p.begin(), p.end());
  }
  const UpAxis up = detectUpAxis(mapped, BodyPlan::kQuadruped);
  for (auto& f : raw)
    for (Vec3& v : f) v = toYUp(v, up);
  // A mirrored (left-handed) export would make the body face backwards: the facing from the
  // left/right joints must agree with the direction from the rump to the withers.
  {
    const auto p = animoToSkeleton(raw[0].data());
    const Vec3 forward = rotateY(Vec3{0, 0, 1}, facingHeading(p.data()));
    const Vec3 body = p[kSpine3] - p[kPelvis];
    if (forward.x * body.x + forward.z * body.z < 0)
      for (auto& f : raw)
        for (Vec3& v : f) v.x = -v.x;
  }
  JointFrames frames = animoClipToSkeleton(raw);
  ClipNormalizeOptions norm;
  norm.plan = BodyPlan::kQuadruped;
  norm.source_fps = source_fps;
  norm.up = UpAxis{};  // already y-up
  if (metres_per_unit) {
    norm.metres_per_unit = metres_per_unit;
  } else {
    // Only m or cm: the other unit candidates would fit tiny or huge animals by accident.
    const double leg = hindLeg(raw[0].data());
    const double expected = expected_leg_m > 0 ? expected_leg_m : 0.4;
    norm.metres_per_unit =
        std::abs(std::log(leg / expected)) <= std::abs(std::log(leg * 0.01 / expected)) ? 1.0
                                                                                        : 0.01;
  }
  return normalizeClip(std::move(frames), norm, npy.string());
}

DatasetImportSummary importAnimoDataset(const fs::path& src, const DatasetImportOptions& opt) {
  const fs::path joints_dir =
      fs::is_directory(src / "new_joints") ? src / "new_joints" : src / "joints";
  const auto files = listFiles(joints_dir, ".npy");
  const auto splits = readSourceSplits(src);
  const std::optional<double> units = unitsOption(opt.units, std::nullopt);
  if (opt.source_fps != 0 &&
      !(opt.source_fps >= kMinSourceFps && opt.source_fps <= kMaxSourceFps)) {
    char fps_text[32];
    std::snprintf(fps_text, sizeof fps_text, "%g", opt.source_fps);
    throw std::runtime_error(std::string("source fps ") + fps_text +
                             ": expected 1 to 1000 frames per second (or 0 for AniMo4D's 30)");
  }
  const double fps = opt.source_fps > 0 ? opt.source_fps : 30;
  const SpeciesTable& table = builtinSpecies();
  const Species* forced = nullptr;
  if (!opt.species.empty()) {
    forced = resolveSpecies(table, opt.species);
    if (!forced) forced = &table.at(opt.species);
  }

  ImportSession session(src, opt, "animo4d");
  std::vector<std::string> order;                            // species ids in first-use order
  std::map<std::string, std::string> new_names;              // new species id -> name as written
  std::map<std::string, std::vector<BoneLengths>> measured;  // new species id -> clips' bones
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string id = files[i].stem().string();
    session.attempt(files[i].string(), [&] {
      const AnimoTexts texts = readAnimoTexts(src / "texts" / (id + ".txt"));
      const Species* known = forced ? forced : resolveSpecies(table, texts.species);
      if (known && known->plan != BodyPlan::kQuadruped)
        throw std::runtime_error("species '" + texts.species + "' resolves to " + known->id +
                                 ", a " + std::string(bodyPlanName(known->plan)) +
                                 "; AniMo4D rigs are quadrupeds");
      const double expected_leg =
          known ? known->bones[kLeftKnee - 1] + known->bones[kLeftAnkle - 1] : 0;
      const MotionClip clip = importAnimoClip(files[i], units, fps, expected_leg);
      std::string species_id;
      if (known) {
        species_id = known->id;
      } else {
        species_id = speciesIdFromName(texts.species);
        new_names.emplace(species_id, texts.species);
        measured[species_id].push_back(boneLengthsOf(clip.frame(0).data()));
      }
      if (std::find(order.begin(), order.end(), species_id) == order.end())
        order.push_back(species_id);
      session.add(id, species_id, clip, texts.captions, splitFor(splits, id),
                  {{"species_name", texts.species}});
    });
    session.progress(static_cast<int>(i + 1), static_cast<int>(files.size()));
  }
  // New species: median bone length over their clips (clip bones are rigid, so frame 0 holds).
  std::vector<Species> used;
  for (const std::string& sid : order) {
    auto it = measured.find(sid);
    if (it == measured.end()) {
      used.push_back(table.at(sid));
      continue;
    }
    BoneLengths bones{};
    for (int b = 0; b < kNumBones; ++b) {
      std::vector<double> v;
      for (const BoneLengths& l : it->second) v.push_back(l[b]);
      bones[b] = upperMedian(v);
    }
    used.push_back(measuredSpecies(new_names.at(sid), bones));
    session.summary().warnings.push_back(
        "species '" + new_names.at(sid) + "' is not in the species table: added as '" + sid +
        "' with bone lengths measured from " + std::to_string(it->second.size()) + " clip(s)");
  }
  return session.finish(SpeciesTable(used));
}

}  // namespace xmogen
