#include "core/dataset_writer.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/motion_features.h"

namespace xmogen {

namespace fs = std::filesystem;

namespace {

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

std::string joinLines(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

// Absolute, symlinks resolved where the path exists, without a trailing separator.
fs::path comparable(const fs::path& p) {
  fs::path c = fs::weakly_canonical(fs::absolute(p)).lexically_normal();
  if (c.filename().empty() && c.has_parent_path() && c != c.root_path()) c = c.parent_path();
  return c;
}

// Whether `inner` is `outer` or lies below it, element by element ("/a/bc" is not inside "/a/b").
bool isWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i)
    if (i == inner.end() || *i != *o) return false;
  return true;
}

}  // namespace

void refuseOutputOverlapping(const fs::path& input, const fs::path& out, const std::string& role) {
  if (input.empty() || out.empty()) return;
  const fs::path in_c = comparable(input), out_c = comparable(out);
  const char* how = nullptr;
  if (in_c == out_c)
    how = "is";
  else if (isWithin(out_c, in_c))
    how = "is inside";
  else if (isWithin(in_c, out_c))
    how = "contains";
  if (!how) return;
  throw std::runtime_error("--out " + out.string() + " " + how + " the " + role + " " +
                           input.string() +
                           "; choose an --out apart from it (the dataset replaces --out as a "
                           "whole, which would delete or mix with the " +
                           role + "'s files)");
}

SplitIndex hashSplit(const std::string& id) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : id) {
    h ^= c;
    h *= 1099511628211ull;
  }
  const uint64_t bucket = h % 10;
  return bucket < 8 ? kTrainSplit : (bucket == 8 ? kValSplit : kTestSplit);
}

DatasetWriter::DatasetWriter(const fs::path& out, bool force) {
  if (out.empty()) throw std::runtime_error("no output folder given");
  out_ = fs::absolute(out).lexically_normal();
  if (out_.filename().empty()) out_ = out_.parent_path();  // "dir/" -> "dir"
  if (fs::exists(out_) && !force)
    throw std::runtime_error(out_.string() + ": already exists (pass --force to replace it)");
  tmp_ = out_.parent_path() /
         (out_.filename().string() + ".partial-" + std::to_string(static_cast<long>(::getpid())));
  removeStalePartials(out_);
  fs::remove_all(tmp_);
  std::error_code ec;
  for (const char* sub : {"joints", "texts", "splits"}) {
    fs::create_directories(tmp_ / sub, ec);
    if (ec)
      throw std::runtime_error((tmp_ / sub).string() + ": cannot create folder: " + ec.message());
  }
}

DatasetWriter::~DatasetWriter() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

void DatasetWriter::writeJoints(const std::string& id, const MotionClip& clip) const {
  writeClipNpy(tmp_ / "joints" / (id + ".npy"), clip);
}

void DatasetWriter::writeCaptions(const std::string& id,
                                  const std::vector<Caption>& captions) const {
  std::string text;
  for (const Caption& c : captions) text += formatCaptionLine(c) + "\n";
  writeFileAtomically(tmp_ / "texts" / (id + ".txt"), text);
}

void DatasetWriter::addClip(const std::string& id, const MotionClip& clip,
                            const std::vector<Caption>& captions, const std::string& meta_json,
                            SplitIndex split) {
  if (clip.frames < 2)
    throw std::invalid_argument(id + ": " + std::to_string(clip.frames) +
                                " frame(s) at 20 fps; a clip needs at least 2");
  // Importers check their sources, but one NaN would poison stats/ and every training step, so
  // the writer refuses it whatever the caller: nothing non-finite enters a dataset.
  for (size_t i = 0; i < clip.xyz.size(); ++i)
    if (!std::isfinite(clip.xyz[i]))
      throw std::invalid_argument(id + ": joint positions are not all finite (frame " +
                                  std::to_string(i / (kNumJoints * 3)) + ", joint " +
                                  std::string(jointName(static_cast<int>(i / 3 % kNumJoints))) +
                                  ")");
  // Finite positions near float32's limit still give infinite velocities, and stats/ with them.
  const MotionFeatures features = encodeFeatures(clip);
  for (float v : features.values)
    if (!std::isfinite(v))
      throw std::invalid_argument(id +
                                  ": its motion features are not finite (joint positions too "
                                  "large for float32 velocities)");
  if (!ids_.insert(id).second)
    throw std::invalid_argument("clip id '" + id + "' is used by two clips");
  writeJoints(id, clip);
  writeCaptions(id, captions);
  meta_lines_.push_back(meta_json);
  splits_[split].push_back(id);
  FeatureMoments m;
  m.add(features);
  if (split == kTrainSplit) train_.merge(m);
  all_.merge(m);
}

std::string DatasetWriter::unusedId(const std::string& base) const {
  std::string id = base;
  for (int n = 2; ids_.count(id); ++n) id = base + "_" + std::to_string(n);
  return id;
}

void DatasetWriter::commit(const std::vector<std::string>& meta_lines,
                           const std::array<std::vector<std::string>, 4>& splits,
                           const SpeciesTable& species, const FeatureStats& stats) {
  if (committed_) throw std::runtime_error(out_.string() + ": dataset already committed");
  writeFileAtomically(tmp_ / "meta.jsonl", joinLines(meta_lines));
  for (int k = 0; k < 4; ++k)
    writeFileAtomically(tmp_ / "splits" / (std::string(kSplitNames[k]) + ".txt"),
                        joinLines(splits[k]));
  species.save(tmp_ / "species.json");
  stats.save(tmp_ / "stats");

  // Swap into place; an old dataset is only removed once the new one is there.
  if (fs::exists(out_)) {
    const fs::path old = out_.parent_path() / (out_.filename().string() + ".old-" +
                                               std::to_string(static_cast<long>(::getpid())));
    fs::rename(out_, old);
    fs::rename(tmp_, out_);
    fs::remove_all(old);
  } else {
    fs::rename(tmp_, out_);
  }
  committed_ = true;
}

void DatasetWriter::commit(const SpeciesTable& species, bool* stats_from_all) {
  if (meta_lines_.empty()) throw std::runtime_error(out_.string() + ": no clips to write");
  const bool from_all = train_.rows < 2;
  if (from_all && all_.rows < 2)
    throw std::runtime_error(out_.string() +
                             ": the clips are too short for feature statistics (need 2 frames)");
  if (stats_from_all) *stats_from_all = from_all;
  commit(meta_lines_, splits_, species, FeatureStats::fromMoments(from_all ? all_ : train_));
}

}  // namespace xmogen
