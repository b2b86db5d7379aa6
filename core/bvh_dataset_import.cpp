// BVH files -> dataset: one clip per file, captions from a CMU index or a `file,caption` list.
#include <algorithm>

#include "core/bvh_import.h"
#include "core/dataset_import.h"
#include "core/import_session.h"

namespace xmogen {

namespace fs = std::filesystem;

namespace {

// Clip ids are file stems made safe for file names in joints/ and texts/.
std::string clipIdFor(const fs::path& file) {
  std::string id;
  for (char c : file.stem().string())
    id +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  return id;
}

}  // namespace

DatasetImportSummary importBvhDataset(const fs::path& src, const DatasetImportOptions& opt) {
  std::vector<fs::path> files;
  if (fs::is_directory(src)) {
    files = listFiles(src, ".bvh");
  } else if (fs::is_regular_file(src)) {
    files.push_back(src);
  } else {
    throw std::runtime_error(src.string() + ": no such file or folder (expected .bvh files)");
  }
  const SpeciesTable& table = builtinSpecies();
  const Species* forced = nullptr;
  if (!opt.species.empty()) {
    forced = resolveSpecies(table, opt.species);
    if (!forced) forced = &table.at(opt.species);
  }
  std::optional<CaptionIndex> captions;
  if (!opt.captions.empty()) captions = CaptionIndex::load(opt.captions);
  std::optional<RigMapping> mapping;
  if (!opt.mapping.empty()) mapping = loadRigMapping(opt.mapping);
  const std::optional<double> units = unitsOption(opt.units, std::nullopt);

  ImportSession session(src, opt, "bvh");
  std::vector<Species> used;
  for (size_t i = 0; i < files.size(); ++i) {
    session.attempt(files[i].string(), [&] {
      BvhImportOptions bo;
      bo.metres_per_unit = units;
      bo.mapping = mapping ? &*mapping : nullptr;
      if (forced) bo.expected_leg_m = forced->bones[kLeftKnee - 1] + forced->bones[kLeftAnkle - 1];
      BvhImportReport report;
      const MotionClip clip = importBvh(files[i], bo, &report);
      const Species* species = forced;
      if (!species) {
        if (report.plan != BodyPlan::kBiped)
          throw std::runtime_error(files[i].string() + ": a " +
                                   std::string(bodyPlanName(report.plan)) +
                                   " rig; pass --species to say which animal it is");
        species = &table.at("human_adult_man");
      }
      if (species->plan != report.plan)
        throw std::runtime_error(files[i].string() + ": the rig is a " +
                                 std::string(bodyPlanName(report.plan)) + " but species " +
                                 species->id + " is a " + std::string(bodyPlanName(species->plan)));
      // Files whose names give the same id ("walk 1.bvh", "walk_1.bvh") get the next free one.
      const std::string id = session.unusedId(clipIdFor(files[i]));
      std::vector<Caption> caps;
      if (captions)
        if (const std::string* c = captions->find(files[i])) caps.push_back({*c, 0, 0});
      if (std::none_of(used.begin(), used.end(),
                       [&](const Species& s) { return s.id == species->id; }))
        used.push_back(*species);
      session.add(id, species->id, clip, caps, hashSplit(id),
                  {{"file", files[i].filename().string()},
                   {"rig", report.table},
                   {"source_fps", report.source_fps},
                   {"metres_per_unit", report.metres_per_unit}});
    });
    session.progress(static_cast<int>(i + 1), static_cast<int>(files.size()));
  }
  return session.finish(SpeciesTable(used));
}

}  // namespace xmogen
