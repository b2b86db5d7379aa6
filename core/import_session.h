// Shared bookkeeping of the dataset importers (internal to core/*_import.cpp): the dataset
// writer, per-clip failure handling (skip and report, or stop under --strict), splits, progress
// and the summary. Every importer goes through it so they all behave the same way.
#pragma once

#include <exception>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/clip_normalize.h"
#include "core/dataset_import.h"
#include "core/dataset_writer.h"

namespace xmogen {

class ImportSession {
 public:
  // `src` is the folder or file being imported: an --out that is it, inside it or around it is
  // refused before the writer exists (its commit would replace the user's source files).
  ImportSession(const std::filesystem::path& src, const DatasetImportOptions& options,
                std::string source_name)
      : options_(options),
        source_(std::move(source_name)),
        writer_(checkedOut(src, options), options.force) {}

  // Runs `fn` for one source item named `what`; a failure is recorded as skipped, or rethrown
  // under options.strict. Returns whether it succeeded.
  template <class F>
  bool attempt(const std::string& what, F&& fn) {
    try {
      fn();
      return true;
    } catch (const std::exception& e) {
      if (options_.strict) throw std::runtime_error(std::string(e.what()) + " (--strict)");
      const std::string msg = e.what();
      // Messages of our readers already start with the file's path; others get it prepended.
      summary_.skipped.push_back(msg.rfind(what, 0) == 0 ? msg : what + ": " + msg);
      return false;
    }
  }

  void add(const std::string& id, const std::string& species, const MotionClip& clip,
           const std::vector<Caption>& captions, SplitIndex split,
           const nlohmann::json& extra = nlohmann::json::object()) {
    // Called inside attempt(): the writer's refusals (a clip under 2 frames, an id used twice)
    // skip the clip like an unreadable file.
    nlohmann::json meta{{"id", id},
                        {"species", species},
                        {"source", source_},
                        {"frames", clip.frames},
                        {"fps", kFps}};
    for (auto it = extra.begin(); it != extra.end(); ++it) meta[it.key()] = it.value();
    writer_.addClip(id, clip, captions, meta.dump(), split);
    ++summary_.imported;
    ++summary_.split_sizes[split];
    summary_.frames += clip.frames;
    if (captions.empty()) ++uncaptioned_;
  }

  void progress(int done, int total) const {
    if (options_.progress) options_.progress(done, total);
  }
  DatasetImportSummary& summary() { return summary_; }
  // `base`, or base_2, base_3, ...: an id no clip of the dataset has yet.
  std::string unusedId(const std::string& base) const { return writer_.unusedId(base); }

  // Commits the dataset with `species` (every species used). Throws, leaving nothing at `out`,
  // when no clip was imported.
  DatasetImportSummary finish(const SpeciesTable& species) {
    if (summary_.imported == 0) {
      std::string msg = "no clip could be imported";
      for (size_t i = 0; i < summary_.skipped.size() && i < 5; ++i)
        msg += "\n  " + summary_.skipped[i];
      if (summary_.skipped.size() > 5)
        msg += "\n  ... and " + std::to_string(summary_.skipped.size() - 5) + " more";
      throw std::runtime_error(msg);
    }
    if (uncaptioned_ > 0)
      summary_.warnings.push_back(std::to_string(uncaptioned_) + " clip" +
                                  (uncaptioned_ == 1 ? " has" : "s have") + " no caption");
    bool stats_from_all = false;
    writer_.commit(species, &stats_from_all);
    if (stats_from_all)
      summary_.warnings.push_back(
          "the train split is empty: stats/ come from every clip instead of the train split");
    for (const Species& s : species.all()) summary_.species.push_back(s.id);
    return summary_;
  }

 private:
  static const std::filesystem::path& checkedOut(const std::filesystem::path& src,
                                                 const DatasetImportOptions& options) {
    refuseOutputOverlapping(src, options.out, "source");
    return options.out;
  }

  const DatasetImportOptions& options_;
  std::string source_;
  DatasetWriter writer_;
  DatasetImportSummary summary_;
  int uncaptioned_ = 0;
};

// Split of `id`: the source's split files when they list it, else hashSplit(id).
inline SplitIndex splitFor(const std::map<std::string, int>& source_splits, const std::string& id) {
  auto it = source_splits.find(id);
  return it == source_splits.end() ? hashSplit(id) : static_cast<SplitIndex>(it->second);
}

// Metres per unit from an --units value; "auto" gives `fallback` (empty = detect).
inline std::optional<double> unitsOption(const std::string& units, std::optional<double> fallback) {
  if (units.empty() || units == "auto") return fallback;
  double m = 0;
  if (!parseLengthUnit(units, &m))
    throw std::runtime_error("--units '" + units + "': expected auto, m, cm, mm, in or cmu");
  return m;
}

// Sorted *.npy files of a folder; throws naming the folder when it is missing.
std::vector<std::filesystem::path> listFiles(const std::filesystem::path& dir,
                                             const std::string& extension);

}  // namespace xmogen
