#include "core/dataset.h"

#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/clip_io.h"
#include "core/number_text.h"
#include "core/sha256.h"

namespace xmogen {

const char* const kSplitNames[4] = {"train", "val", "test", "test_unseen"};

namespace {

std::vector<std::string> readLines(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

}  // namespace

Caption parseCaptionLine(const std::string& line, const std::string& where) {
  Caption c;
  const size_t first = line.find('#');
  if (first == std::string::npos) {
    c.text = line;
    return c;
  }
  // The times are the last two fields, so a caption that itself contains '#' still parses.
  const size_t last = line.rfind('#');
  const size_t middle = line.rfind('#', last - 1);
  if (middle == std::string::npos || middle < first)
    throw std::runtime_error(where + ": expected caption#start_sec#end_sec");
  c.text = line.substr(0, middle);
  const std::optional<double> start = parseFiniteNumber(line.substr(middle + 1, last - middle - 1));
  const std::optional<double> end = parseFiniteNumber(line.substr(last + 1));
  if (!start || !end)
    throw std::runtime_error(where +
                             ": start and end must be finite numbers in seconds "
                             "(caption#start_sec#end_sec)");
  c.start_s = *start;
  c.end_s = *end;
  if (c.start_s < 0 || c.end_s < 0 || (c.end_s > 0 && c.end_s < c.start_s))
    throw std::runtime_error(where + ": expected 0 <= start_sec <= end_sec (0#0 = whole clip)");
  return c;
}

std::string formatCaptionLine(const Caption& c) {
  std::ostringstream os;
  os << c.text << '#' << c.start_s << '#' << c.end_s;
  return os.str();
}

Dataset Dataset::open(const std::filesystem::path& dir) {
  Dataset d;
  d.dir_ = dir;
  if (!std::filesystem::is_directory(dir))
    throw std::runtime_error(dir.string() + ": not a dataset folder (no such directory)");
  d.species_ = SpeciesTable::load(dir / "species.json");
  const auto meta_path = dir / "meta.jsonl";
  const auto lines = readLines(meta_path);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::string where = meta_path.string() + ":" + std::to_string(i + 1);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(lines[i]);
    } catch (const nlohmann::json::parse_error& e) {
      throw std::runtime_error(where + ": not valid JSON: " + e.what());
    }
    ClipMeta m;
    try {
      m.id = j.at("id").get<std::string>();
      m.species = j.at("species").get<std::string>();
      m.source = j.at("source").get<std::string>();
      m.frames = j.at("frames").get<int>();
      m.fps = j.at("fps").get<int>();
      if (j.contains("actions")) m.actions = j["actions"].get<std::vector<std::string>>();
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(where +
                               ": expected fields id, species, source (strings) and "
                               "frames, fps (integers): " +
                               e.what());
    }
    if (m.fps != kFps)
      throw std::runtime_error(where + ": fps is " + std::to_string(m.fps) + ", expected " +
                               std::to_string(kFps) + " (importers resample)");
    if (!d.species_.find(m.species))
      throw std::runtime_error(where + ": species '" + m.species + "' is not in species.json");
    d.clips_.push_back(std::move(m));
  }
  for (const char* name : kSplitNames) {
    const auto path = dir / "splits" / (std::string(name) + ".txt");
    if (!std::filesystem::exists(path)) continue;
    auto& ids = d.splits_[name];
    for (const std::string& l : readLines(path))
      if (!l.empty()) ids.push_back(l);
  }
  return d;
}

const std::vector<std::string>& Dataset::split(const std::string& name) const {
  static const std::vector<std::string> empty;
  auto it = splits_.find(name);
  return it == splits_.end() ? empty : it->second;
}

MotionClip Dataset::readClip(const std::string& id) const {
  return readClipNpy(dir_ / "joints" / (id + ".npy"));
}

std::vector<Caption> Dataset::readCaptions(const std::string& id) const {
  const auto path = dir_ / "texts" / (id + ".txt");
  std::vector<Caption> out;
  const auto lines = readLines(path);
  for (size_t i = 0; i < lines.size(); ++i)
    if (!lines[i].empty())
      out.push_back(parseCaptionLine(lines[i], path.string() + ":" + std::to_string(i + 1)));
  return out;
}

FeatureStats Dataset::readStats() const { return FeatureStats::load(dir_ / "stats"); }

std::string Dataset::fingerprint() const {
  std::string parts;
  for (const char* file : {"meta.jsonl", "splits/train.txt", "stats/mean.npy", "stats/std.npy"}) {
    const std::filesystem::path p = dir_ / file;
    parts += std::string(file) + " " + (std::filesystem::exists(p) ? sha256File(p) : "-") + "\n";
  }
  return sha256Hex(parts);
}

}  // namespace xmogen
