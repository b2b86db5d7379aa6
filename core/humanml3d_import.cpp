// HumanML3D and KIT-ML importers: both come as new_joints/ID.npy + texts/ID.txt + split files
// (KIT-ML in HumanML3D's own preprocessing of it).
#include <algorithm>
#include <fstream>

#include "core/clip_io.h"
#include "core/clip_normalize.h"
#include "core/dataset_import.h"
#include "core/import_session.h"
#include "core/npy.h"
#include "core/utf8_text.h"

namespace xmogen {

namespace fs = std::filesystem;

namespace {

enum Kit : int {
  kKitRoot = 0,
  kKitBp,
  kKitBt,
  kKitBln,
  kKitBun,
  kKitLShoulder,
  kKitLElbow,
  kKitLWrist,
  kKitRShoulder,
  kKitRElbow,
  kKitRWrist,
  kKitLHip,
  kKitLKnee,
  kKitLAnkle,
  kKitLMidFoot,
  kKitLToe,
  kKitRHip,
  kKitRKnee,
  kKitRAnkle,
  kKitRMidFoot,
  kKitRToe
};

// Captions of one clip from texts/ID.txt in HumanML3D format; an absent file gives none.
// A folder in its place is refused: read as a file it gives no lines, and the clip would be
// imported silently without its captions.
std::vector<Caption> readHumanMl3dTexts(const fs::path& path) {
  std::vector<Caption> out;
  if (!fs::exists(path)) return out;
  if (fs::is_directory(path))
    throw std::runtime_error(path.string() + ": is a folder; expected the clip's captions file");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) dropUtf8Bom(&line);
    if (line.empty() || line == "\r") continue;
    out.push_back(parseHumanMl3dTextLine(line, path.string() + ":" + std::to_string(n)));
  }
  return out;
}

const Species& humanSpecies(const DatasetImportOptions& opt) {
  const SpeciesTable& table = builtinSpecies();
  if (opt.species.empty()) return table.at("human_adult_man");
  const Species* s = resolveSpecies(table, opt.species);
  if (!s) s = &table.at(opt.species);  // at() throws with suggestions
  if (s->plan != BodyPlan::kBiped)
    throw std::runtime_error("--species " + opt.species + ": " + s->id + " is a " +
                             std::string(bodyPlanName(s->plan)) +
                             "; HumanML3D and KIT-ML clips are human (biped) motion");
  return *s;
}

enum class Layout { kHumanMl3d, kKit };

DatasetImportSummary importJointsAndTexts(const fs::path& src, const DatasetImportOptions& opt,
                                          Layout layout) {
  const Species& species = humanSpecies(opt);
  const auto files = listFiles(src / "new_joints", ".npy");
  const auto splits = readSourceSplits(src);
  const bool kit = layout == Layout::kKit;
  const std::optional<double> units = unitsOption(opt.units, kit ? 0.001 : 1.0);
  ImportSession session(src, opt, kit ? "kit" : "humanml3d");
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string id = files[i].stem().string();
    session.attempt(files[i].string(), [&] {
      MotionClip clip;
      if (kit) {
        clip = importKitClip(files[i], *units, 12.5);
      } else {
        clip = readClipNpy(files[i]);
        // HumanML3D joints are already metres, y-up, facing +Z at 20 fps: stored unchanged.
        if (*units != 1.0)
          for (float& v : clip.xyz) v = static_cast<float>(v * *units);
      }
      const auto captions = readHumanMl3dTexts(src / "texts" / (id + ".txt"));
      session.add(id, species.id, clip, captions, splitFor(splits, id));
    });
    session.progress(static_cast<int>(i + 1), static_cast<int>(files.size()));
  }
  if (!splits.empty()) {
    int unlisted = 0;
    for (const auto& f : files) unlisted += splits.count(f.stem().string()) == 0;
    if (unlisted > 0)
      session.summary().warnings.push_back(std::to_string(unlisted) +
                                           " clips are in no split file: split by id hash");
  }
  return session.finish(SpeciesTable({species}));
}

}  // namespace

std::vector<fs::path> listFiles(const fs::path& dir, const std::string& extension) {
  if (!fs::is_directory(dir))
    throw std::runtime_error(dir.string() + ": no such folder (expected " + extension +
                             " files there)");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (e.is_regular_file() && ext == extension) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw std::runtime_error(dir.string() + ": no " + extension + " files");
  return out;
}

std::array<Vec3, kNumJoints> kitToSkeleton(const Vec3* k) {
  std::array<Vec3, kNumJoints> p;
  p[kPelvis] = k[kKitRoot];
  p[kSpine1] = k[kKitBp];
  p[kSpine2] = lerp(k[kKitBp], k[kKitBt], 0.5);
  p[kSpine3] = k[kKitBt];
  p[kNeck] = k[kKitBln];
  p[kHead] = k[kKitBun];
  p[kLeftCollar] = lerp(k[kKitBln], k[kKitLShoulder], 0.5);
  p[kRightCollar] = lerp(k[kKitBln], k[kKitRShoulder], 0.5);
  p[kLeftShoulder] = k[kKitLShoulder];
  p[kRightShoulder] = k[kKitRShoulder];
  p[kLeftElbow] = k[kKitLElbow];
  p[kRightElbow] = k[kKitRElbow];
  p[kLeftWrist] = k[kKitLWrist];
  p[kRightWrist] = k[kKitRWrist];
  p[kLeftHip] = k[kKitLHip];
  p[kRightHip] = k[kKitRHip];
  p[kLeftKnee] = k[kKitLKnee];
  p[kRightKnee] = k[kKitRKnee];
  p[kLeftAnkle] = k[kKitLAnkle];
  p[kRightAnkle] = k[kKitRAnkle];
  p[kLeftFoot] = k[kKitLToe];
  p[kRightFoot] = k[kKitRToe];
  p[kTail1] = p[kTail2] = p[kTail3] = k[kKitRoot];  // humans: tail on the pelvis
  return p;
}

MotionClip importKitClip(const fs::path& npy, double metres_per_unit, double source_fps) {
  const NpyArray a = readNpy(npy);
  if (a.shape.size() != 3 || a.shape[0] < 1 || a.shape[1] != kKitJoints || a.shape[2] != 3)
    throw std::runtime_error(npy.string() + ": expected a KIT-ML array of shape (T, 21, 3)");
  JointFrames frames(a.shape[0]);
  for (int64_t t = 0; t < a.shape[0]; ++t) {
    Vec3 k[kKitJoints];
    for (int j = 0; j < kKitJoints; ++j) {
      const double* v = &a.data[(t * kKitJoints + j) * 3];
      k[j] = {v[0], v[1], v[2]};
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        throw std::runtime_error(npy.string() + ": frame " + std::to_string(t) + " joint " +
                                 std::to_string(j) + " is not finite");
    }
    const auto p = kitToSkeleton(k);
    frames[t].assign(p.begin(), p.end());
  }
  ClipNormalizeOptions norm;
  norm.plan = BodyPlan::kBiped;
  norm.source_fps = source_fps;
  norm.metres_per_unit = metres_per_unit;
  return normalizeClip(std::move(frames), norm, npy.string());
}

DatasetImportSummary importHumanMl3dDataset(const fs::path& src, const DatasetImportOptions& opt) {
  return importJointsAndTexts(src, opt, Layout::kHumanMl3d);
}

DatasetImportSummary importKitDataset(const fs::path& src, const DatasetImportOptions& opt) {
  return importJointsAndTexts(src, opt, Layout::kKit);
}

}  // namespace xmogen
