// Text side of the importers: source caption lines, split files, species names, BVH captions.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/atomic_file.h"
#include "core/csv_reader.h"
#include "core/dataset_import.h"
#include "core/gravity.h"
#include "core/number_text.h"
#include "core/utf8_text.h"

namespace xmogen {

namespace {

std::vector<std::string> splitOn(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

double parseSeconds(const std::string& field, const std::string& where, const char* name,
                    const char* format) {
  const std::string f = trim(field);
  const std::optional<double> v = parseFiniteNumber(f);
  if (!v || *v < 0)
    throw std::runtime_error(where + ": field '" + name + "' is '" + f +
                             "', expected a number of seconds >= 0 (" + format + ")");
  return *v;
}

// caption + times from fields[first..]: caption may itself contain '#', so the caption is
// everything between the fixed leading fields and the last three (tokens, start, end).
Caption captionFromFields(const std::vector<std::string>& f, size_t lead, const std::string& where,
                          const char* format) {
  Caption c;
  for (size_t i = lead; i + 3 < f.size(); ++i) c.text += (i > lead ? "#" : "") + f[i];
  c.text = trim(c.text);
  c.start_s = parseSeconds(f[f.size() - 2], where, "start", format);
  c.end_s = parseSeconds(f[f.size() - 1], where, "end", format);
  if (c.text.empty()) throw std::runtime_error(where + ": the caption is empty (" + format + ")");
  if (c.end_s > 0 && c.end_s < c.start_s)
    throw std::runtime_error(where + ": end (" + f.back() + ") is before start (" +
                             f[f.size() - 2] + "); expected start <= end or 0#0 (" + format + ")");
  return c;
}

// Captions become training text and JSON; bytes that are not UTF-8 (a Latin-1 export) would
// reach the model as garbage or fail later far from the file, so they are refused here.
[[noreturn]] void failUtf8(const std::string& where, size_t byte_in_line) {
  throw std::runtime_error(where + ": not valid UTF-8 (byte " + std::to_string(byte_in_line + 1) +
                           " of the line); expected UTF-8 text");
}

void requireUtf8(const std::string& line, const std::string& where) {
  if (const size_t bad = invalidUtf8Offset(line); bad != std::string::npos) failUtf8(where, bad);
}

std::string foldName(const std::string& s) {
  std::string out;
  for (char ch : trim(s)) {
    const unsigned char c = static_cast<unsigned char>(ch);
    out += (c == ' ' || c == '-' || c == '_') ? '_' : static_cast<char>(std::tolower(c));
  }
  return out;
}

// foldName with everything but [a-z0-9_] dropped: the form of a species id.
std::string idKey(const std::string& s) {
  std::string id;
  for (char ch : foldName(s))
    if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_') id += ch;
  return id;
}

}  // namespace

Caption parseHumanMl3dTextLine(const std::string& raw, const std::string& where) {
  const char* format = "expected caption#tokens#start#end";
  requireUtf8(raw, where);
  std::string line = raw;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto f = splitOn(line, '#');
  if (f.size() < 4)
    throw std::runtime_error(where + ": " + std::to_string(f.size()) + " '#'-separated field" +
                             (f.size() == 1 ? "" : "s") + ", " + format);
  return captionFromFields(f, 0, where, format);
}

AnimoTextLine parseAnimoTextLine(const std::string& raw, const std::string& where) {
  const char* format = "expected species#gender#caption#tokens#start#end";
  requireUtf8(raw, where);
  std::string line = raw;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto f = splitOn(line, '#');
  if (f.size() < 6)
    throw std::runtime_error(where + ": " + std::to_string(f.size()) + " '#'-separated field" +
                             (f.size() == 1 ? "" : "s") + ", " + format);
  AnimoTextLine a;
  a.species = trim(f[0]);
  a.gender = trim(f[1]);
  if (a.species.empty())
    throw std::runtime_error(where + ": the species field is empty (" + std::string(format) + ")");
  a.caption = captionFromFields(f, 2, where, format);
  return a;
}

std::map<std::string, int> readSourceSplits(const std::filesystem::path& src) {
  std::map<std::string, int> out;
  for (int k = 0; k < 3; ++k) {
    const auto path = src / (std::string(kSplitNames[k]) + ".txt");
    if (!std::filesystem::exists(path)) continue;
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
    std::string line;
    for (bool first = true; std::getline(in, line); first = false) {
      if (first) dropUtf8Bom(&line);
      line = trim(line);
      // The first listing wins: an id in two split files is a source error we do not amplify.
      if (!line.empty()) out.emplace(line, k);
    }
  }
  return out;
}

const Species* resolveSpecies(const SpeciesTable& table, const std::string& name) {
  // Compared in id form, so a name resolves whenever its new id would clash with a known one.
  const std::string key = idKey(name);
  if (key.empty()) return nullptr;
  for (const Species& s : table.all())
    if (idKey(s.id) == key || idKey(s.display_name) == key ||
        (!s.wordnet_lemma.empty() && idKey(s.wordnet_lemma) == key))
      return &s;
  return nullptr;
}

std::string speciesIdFromName(const std::string& name) {
  const std::string id = idKey(name);
  if (id.empty()) throw std::runtime_error("species name '" + name + "' has no letters or digits");
  return id;
}

Species measuredSpecies(const std::string& name, const BoneLengths& bones) {
  Species s;
  s.id = speciesIdFromName(name);
  s.display_name = trim(name);
  std::transform(s.display_name.begin(), s.display_name.end(), s.display_name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  s.wordnet_lemma = s.id;  // WordNet writes multi-word nouns with underscores
  s.family = "unknown";
  s.plan = BodyPlan::kQuadruped;
  s.bones = bones;
  // Tail bones are all zero exactly when the species has no tail (species.h rule 2).
  const double tail = bones[kTail1 - 1] + bones[kTail2 - 1] + bones[kTail3 - 1];
  s.has_tail = tail > 1e-3;
  if (!s.has_tail) s.bones[kTail1 - 1] = s.bones[kTail2 - 1] = s.bones[kTail3 - 1] = 0;
  for (int j = 1; j < kNumJoints; ++j)
    if (j < kTail1 && !(s.bones[j - 1] > 0)) s.bones[j - 1] = 1e-3;  // rule 2: non-tail > 0
  const auto rest = restPose(BodyPlan::kQuadruped, s.bones);
  s.hip_height_m = rest[kLeftHip].y;
  s.shoulder_height_m = rest[kLeftShoulder].y;
  // Froude numbers v^2 / (g h): walk ~0.25, trot ~1, fast gallop ~3 for most quadrupeds
  // (Alexander & Jayes 1983); only a first guess for the zoo, the clips carry the real motion.
  const double gh = kGravityMps2 * std::max(s.hip_height_m, 0.05);
  s.gait.walk_speed_mps = std::sqrt(0.25 * gh);
  s.gait.trot_speed_mps = std::sqrt(1.0 * gh);
  s.gait.top_speed_mps = std::sqrt(3.0 * gh);
  s.gait.gaits = {"walk", "trot", "gallop"};
  s.source = "bone lengths measured from imported clips (median per bone)";
  return s;
}

namespace {

// A CSV field that starts at `at` with a double quote, unquoted ("" is one quote); `*end` is set
// past the closing quote. Nullopt when the quote is not closed on the line.
std::optional<std::string> quotedField(const std::string& line, size_t at, size_t* end) {
  std::string out;
  for (size_t i = at + 1; i < line.size(); ++i) {
    if (line[i] != '"') {
      out += line[i];
    } else if (i + 1 < line.size() && line[i + 1] == '"') {
      out += '"';
      ++i;
    } else {
      *end = i + 1;
      return out;
    }
  }
  return std::nullopt;
}

// The file and caption cells of a two-column captions line. The file may be quoted as RFC 4180
// writes it ("01_01.bvh"); a comma file's caption is the rest of the line, unquoted when the
// whole rest is one quoted field ("a person jumps, then turns"), else as written, so that an
// unquoted caption may hold commas; a tab file's caption is its second column (wider TSVs, the
// MANN dog's labels.tsv, work too). Nullopt when there is no second column.
std::optional<std::pair<std::string, std::string>> splitCaptionLine(const std::string& line,
                                                                    char separator,
                                                                    const std::string& where) {
  std::string file;
  size_t cut = 0;
  const size_t lead = line.find_first_not_of(" \t");
  if (lead != std::string::npos && line[lead] == '"') {
    size_t end = 0;
    const std::optional<std::string> f = quotedField(line, lead, &end);
    if (!f) throw std::runtime_error(where + ": the file name's quote is not closed");
    file = *f;
    cut = line.find(separator, end);
  } else {
    cut = line.find(separator);
    if (cut != std::string::npos) file = line.substr(0, cut);
  }
  if (cut == std::string::npos) return std::nullopt;
  std::string caption = line.substr(cut + 1);
  if (separator == '\t') caption = caption.substr(0, caption.find('\t'));
  const size_t q = caption.find_first_not_of(" \t");
  if (q != std::string::npos && caption[q] == '"') {
    size_t end = 0;
    const std::optional<std::string> c = quotedField(caption, q, &end);
    if (c && caption.find_first_not_of(" \t", end) == std::string::npos) caption = *c;
  }
  return std::make_pair(file, caption);
}

}  // namespace

CaptionIndex CaptionIndex::load(const std::filesystem::path& path) {
  CaptionIndex index;
  std::string text = readFile(path);
  dropUtf8Bom(&text);
  // The whole text at once, before either format is parsed, so every caption is covered.
  if (const size_t bad = invalidUtf8Offset(text); bad != std::string::npos) {
    const size_t newline = text.rfind('\n', bad);
    const size_t line_start = newline == std::string::npos ? 0 : newline + 1;
    const auto line = 1 + std::count(text.begin(), text.begin() + line_start, '\n');
    failUtf8(path.string() + ":" + std::to_string(line), bad - line_start);
  }
  const size_t eol = text.find('\n');
  const std::string first = text.substr(0, eol);
  const bool tabs = first.find('\t') != std::string::npos;
  std::string lower = first;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!tabs && lower.find("subject") != std::string::npos &&
      lower.find("trial") != std::string::npos) {
    const CsvTable csv = readCsv(path);
    std::string subject, trial, description;
    for (const std::string& h : csv.header) {
      std::string l = foldName(h);
      if (l.find("subject") != std::string::npos)
        subject = h;
      else if (l.find("trial") != std::string::npos)
        trial = h;
      else if (l.find("desc") != std::string::npos)
        description = h;
    }
    if (subject.empty() || trial.empty() || description.empty())
      throw std::runtime_error(path.string() +
                               ":1: a CMU index needs Subject, Trial and Description columns");
    index.cmu_ = true;
    for (size_t r = 0; r < csv.rows.size(); ++r) {
      const auto& row = csv.rows[r];
      const std::string where = path.string() + ":" + std::to_string(csv.line_numbers[r]);
      // The whole cell, as a number of the index's size: stoi read "2a" as 2 and let a 12-digit
      // cell escape as a bare "stoi" error.
      const auto number = [&](const std::string& column) {
        const std::string cell = trim(row.at(column));
        const std::optional<long long> v = parseWholeNumber(cell);
        if (!v || *v < 0 || *v > 1000000)
          throw std::runtime_error(where + ": subject and trial must be whole numbers, got '" +
                                   cell + "'");
        return *v;
      };
      const long long s = number(subject), t = number(trial);
      const std::string d = trim(row.at(description));
      if (!d.empty()) index.by_key_.emplace(std::to_string(s) + "_" + std::to_string(t), d);
    }
    return index;
  }
  // Two columns: file,caption (comma or tab); a header line naming the columns is skipped.
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const std::string where = path.string() + ":" + std::to_string(n);
    const std::optional<std::pair<std::string, std::string>> cells =
        splitCaptionLine(line, tabs ? '\t' : ',', where);
    if (!cells)
      throw std::runtime_error(where + ": expected two columns file" + (tabs ? "<TAB>" : ",") +
                               "caption");
    const std::string file = trim(cells->first);
    std::string caption = trim(cells->second);
    if (n == 1 &&
        (foldName(file) == "file" || foldName(file) == "filename" || foldName(file) == "clip"))
      continue;
    if (!caption.empty())
      index.by_key_.emplace(std::filesystem::path(file).stem().string(), caption);
  }
  return index;
}

const std::string* CaptionIndex::find(const std::filesystem::path& bvh_file) const {
  const std::string stem = bvh_file.stem().string();
  std::string key = stem;
  if (cmu_) {
    static const std::regex cmu_name(R"(^0*(\d+)_0*(\d+)$)");
    std::smatch m;
    if (!std::regex_match(stem, m, cmu_name)) return nullptr;
    key = m[1].str() + "_" + m[2].str();
  }
  auto it = by_key_.find(key);
  return it == by_key_.end() ? nullptr : &it->second;
}

}  // namespace xmogen
