#include "core/project_file.h"

#include <cstring>
#include <initializer_list>
#include <limits>

#include "core/atomic_file.h"
#include "core/base64.h"
#include "core/utf8_text.h"

namespace xmogen {

namespace {

static_assert(sizeof(float) == 4, "project files store float32");

bool littleEndian() {
  const uint32_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

std::string encodeMotion(const MotionClip& clip) {
  if (!littleEndian()) throw std::runtime_error("project files need a little-endian machine");
  return base64Encode(std::string_view(reinterpret_cast<const char*>(clip.xyz.data()),
                                       clip.xyz.size() * sizeof(float)));
}

// Reads fields of one JSON object, naming `where` ("takes[2]") in every error.
class Fields {
 public:
  Fields(const nlohmann::json& j, std::string source, std::string where)
      : j_(j), source_(std::move(source)), where_(std::move(where)) {
    if (!j_.is_object()) fail("", "expected an object");
  }

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    std::string path = where_;
    if (!field.empty()) path += (path.empty() ? "" : ".") + field;
    throw ProjectFileError(source_ + ": " + (path.empty() ? "" : path + ": ") + what);
  }

  const nlohmann::json& at(const std::string& field) const {
    const auto it = j_.find(field);
    if (it == j_.end()) fail(field, "missing");
    return *it;
  }
  std::string text(const std::string& field) const {
    const auto& v = at(field);
    if (!v.is_string()) fail(field, "expected a string");
    return v.get<std::string>();
  }
  int64_t integer(const std::string& field, int64_t min, int64_t max) const {
    const auto& v = at(field);
    if (!v.is_number_integer()) fail(field, "expected an integer");
    // Above int64's range JSON reads it as unsigned: say the number the file holds.
    if (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(max))
      fail(field, "expected " + std::to_string(min) + " .. " + std::to_string(max) + ", got " +
                      std::to_string(v.get<uint64_t>()));
    const int64_t x = v.get<int64_t>();
    if (x < min || x > max)
      fail(field, "expected " + std::to_string(min) + " .. " + std::to_string(max) + ", got " +
                      std::to_string(x));
    return x;
  }
  uint64_t unsignedInteger(const std::string& field) const {
    const auto& v = at(field);
    if (!v.is_number_unsigned()) fail(field, "expected an integer >= 0");
    return v.get<uint64_t>();
  }
  double number(const std::string& field) const {
    const auto& v = at(field);
    if (!v.is_number()) fail(field, "expected a number");
    return v.get<double>();
  }
  const std::string& source() const { return source_; }
  std::string child(const std::string& field) const {
    return where_.empty() ? field : where_ + "." + field;
  }

 private:
  const nlohmann::json& j_;
  std::string source_, where_;
};

constexpr int64_t kMaxInt = std::numeric_limits<int>::max();

MotionClip decodeMotion(const Fields& f) {
  const Fields m(f.at("motion"), f.source(), f.child("motion"));
  const int frames = static_cast<int>(m.integer("frames", 1, kMaxInt));
  if (m.text("encoding") != "float32le-base64") m.fail("encoding", "expected \"float32le-base64\"");
  std::string bytes;
  try {
    bytes = base64Decode(m.text("data"));
  } catch (const std::invalid_argument& e) {
    m.fail("data", e.what());
  }
  // Checked before allocating: a damaged frame count must not ask for gigabytes.
  const uint64_t expected = static_cast<uint64_t>(frames) * kNumJoints * 3 * sizeof(float);
  if (bytes.size() != expected)
    m.fail("data", "expected " + std::to_string(expected) + " bytes for " + std::to_string(frames) +
                       " frames of 25 joints, got " + std::to_string(bytes.size()));
  MotionClip clip(frames);
  if (!littleEndian()) throw std::runtime_error("project files need a little-endian machine");
  std::memcpy(clip.xyz.data(), bytes.data(), bytes.size());
  return clip;
}

nlohmann::json bonesJson(const std::optional<BoneLengths>& bones) {
  if (!bones) return nullptr;
  return std::vector<double>(bones->begin(), bones->end());
}

std::optional<BoneLengths> bonesFrom(const Fields& f, const std::string& field) {
  const nlohmann::json& v = f.at(field);
  if (v.is_null()) return std::nullopt;
  if (!v.is_array() || v.size() != static_cast<size_t>(kNumBones))
    f.fail(field,
           "expected null or an array of " + std::to_string(kNumBones) + " bone lengths (metres)");
  BoneLengths b{};
  for (int i = 0; i < kNumBones; ++i) {
    if (!v[static_cast<size_t>(i)].is_number())
      f.fail(field, "element " + std::to_string(i) + " is " + v[static_cast<size_t>(i)].dump() +
                        "; expected a number (metres)");
    b[i] = v[static_cast<size_t>(i)].get<double>();
  }
  return b;
}

nlohmann::json draftToJson(const ProjectDraft& d) {
  nlohmann::json preview = nullptr;
  if (d.preview_bones)
    preview = {{"species", d.preview_species}, {"bones", bonesJson(d.preview_bones)}};
  return {{"prompt", d.prompt},
          {"species", d.species},
          {"frames", d.frames},
          {"seed", d.seed},
          {"guidance", d.guidance},
          {"quality", d.final_quality ? "final" : "draft"},
          {"variants", d.variants},
          {"bones", bonesJson(d.bones)},
          {"bones_source", d.bones_source},
          {"invent_name", d.invent_name},
          {"preview", preview}};
}

ProjectDraft draftFromJson(const nlohmann::json& j, const std::string& source) {
  const Fields f(j, source, "draft");
  ProjectDraft d;
  d.prompt = f.text("prompt");
  d.species = f.text("species");
  d.frames = static_cast<int>(f.integer("frames", 0, kMaxInt));
  d.seed = f.unsignedInteger("seed");
  d.guidance = f.number("guidance");
  const std::string quality = f.text("quality");
  if (quality != "draft" && quality != "final") f.fail("quality", "expected draft or final");
  d.final_quality = quality == "final";
  d.variants = static_cast<int>(f.integer("variants", 1, kMaxVariants));
  d.bones = bonesFrom(f, "bones");
  d.bones_source = f.text("bones_source");
  d.invent_name = f.text("invent_name");
  if (const auto& p = f.at("preview"); !p.is_null()) {
    const Fields pf(p, source, "draft.preview");
    d.preview_species = pf.text("species");
    d.preview_bones = bonesFrom(pf, "bones");
    if (!d.preview_bones)
      pf.fail("bones",
              "expected an array of " + std::to_string(kNumBones) + " bone lengths (metres)");
  }
  return d;
}

// The first bytes of `s`, at most `max_bytes`, cut between UTF-8 characters and before a
// malformed one (so the result is valid UTF-8 whatever the file held).
std::string_view utf8BytePrefix(std::string_view s, size_t max_bytes) {
  size_t end = 0;
  while (end < s.size()) {
    uint32_t code = 0;
    const size_t n = decodeUtf8(s, end, &code);
    if (n == 0 || end + n > max_bytes) break;
    end += n;
  }
  return s.substr(0, end);
}

}  // namespace

std::string shortenQuotedJsonText(const std::string& what) {
  // nlohmann's messages: "...; last read: 'TEXT'" optionally followed by "; expected NAME" (NAME
  // one of its lexer's token names), and "number overflow parsing 'TEXT'".
  static const char* const kExpected[] = {"<uninitialized>",
                                          "true literal",
                                          "false literal",
                                          "null literal",
                                          "string literal",
                                          "number literal",
                                          "'['",
                                          "'{'",
                                          "']'",
                                          "'}'",
                                          "':'",
                                          "','",
                                          "<parse error>",
                                          "end of input",
                                          "<end of input>",
                                          "'[', '{', or a literal",
                                          "unknown token"};
  size_t begin = std::string::npos;
  for (const char* marker : {"; last read: '", "number overflow parsing '"})
    if (const size_t at = what.find(marker); at != std::string::npos) {
      begin = at + std::strlen(marker);
      break;
    }
  if (begin == std::string::npos) return what;
  const auto endsWith = [&](const std::string& tail) {
    return what.size() >= begin + tail.size() &&
           what.compare(what.size() - tail.size(), tail.size(), tail) == 0;
  };
  std::string tail = "'";
  for (const char* name : kExpected)
    if (endsWith(std::string("'; expected ") + name)) {
      tail = std::string("'; expected ") + name;
      break;
    }
  if (!endsWith(tail)) return what;  // not the form above: left as it is
  const std::string_view quoted =
      std::string_view(what).substr(begin, what.size() - tail.size() - begin);
  const std::string_view excerpt = utf8BytePrefix(quoted, kQuotedJsonTextBytes);
  if (excerpt.size() == quoted.size()) return what;
  return what.substr(0, begin) + std::string(excerpt) + "...'" + " (" +
         std::to_string(quoted.size()) + " bytes, the first " + std::to_string(excerpt.size()) +
         " shown)" + tail.substr(1);
}

nlohmann::json projectToJson(const Project& project) {
  nlohmann::json takes = nlohmann::json::array();
  for (const Take& t : project.takes) {
    takes.push_back({{"id", t.id},
                     {"name", t.name},
                     {"origin", takeOriginName(t.origin)},
                     {"sources", t.sources},
                     {"prompt", t.prompt},
                     {"species", t.species},
                     {"seed", t.seed},
                     {"guidance", t.guidance},
                     {"steps", t.steps},
                     {"status", takeStatusName(t.status)},
                     {"track", t.track},
                     {"start_frame", t.start_frame},
                     {"motion",
                      {{"frames", t.frames()},
                       {"encoding", "float32le-base64"},
                       {"data", t.motion ? encodeMotion(*t.motion) : ""}}}});
  }
  nlohmann::json mask = nullptr;
  if (project.mask)
    mask = {
        {"take", project.mask->take}, {"begin", project.mask->begin}, {"end", project.mask->end}};
  nlohmann::json j = {{"format", "xmogen-project"},
                      {"version", kProjectFormatVersion},
                      {"fps", kFps},
                      {"next_take_id", project.next_take_id},
                      {"selected_take", project.selected_take},
                      {"mask", mask},
                      {"takes", takes}};
  if (project.draft) j["draft"] = draftToJson(*project.draft);
  return j;
}

Project projectFromJson(const nlohmann::json& j, const std::string& source) {
  const Fields f(j, source, "");
  if (f.text("format") != "xmogen-project") f.fail("format", "expected \"xmogen-project\"");
  if (f.integer("version", 0, kMaxInt) != kProjectFormatVersion)
    f.fail("version", "expected " + std::to_string(kProjectFormatVersion) +
                          " (a project of another xmogen version)");
  if (f.integer("fps", 1, 1000) != kFps) f.fail("fps", "expected " + std::to_string(kFps));
  Project p;
  // Take ids stop at kMaxTakeId (rule 1): the studio counts on next_take_id + 1 not overflowing.
  p.next_take_id = static_cast<int>(f.integer("next_take_id", 1, kMaxTakeId));
  p.selected_take = static_cast<int>(f.integer("selected_take", 0, kMaxTakeId));
  if (const auto& m = f.at("mask"); !m.is_null()) {
    const Fields mf(m, source, "mask");
    p.mask = Mask{static_cast<int>(mf.integer("take", 1, kMaxTakeId)),
                  static_cast<int>(mf.integer("begin", 0, kMaxInt)),
                  static_cast<int>(mf.integer("end", 0, kMaxInt))};
  }
  const auto& takes = f.at("takes");
  if (!takes.is_array()) f.fail("takes", "expected an array");
  for (size_t i = 0; i < takes.size(); ++i) {
    const Fields t(takes[i], source, "takes[" + std::to_string(i) + "]");
    Take take;
    take.id = static_cast<int>(t.integer("id", 1, kMaxTakeId));
    take.name = t.text("name");
    if (!parseTakeOrigin(t.text("origin"), &take.origin))
      t.fail("origin", "expected generated, edited, transition or imported");
    const auto& sources = t.at("sources");
    if (!sources.is_array()) t.fail("sources", "expected an array of take ids");
    for (const auto& s : sources) {
      if (!s.is_number_integer() || s.get<int64_t>() < 1 || s.get<int64_t>() > kMaxTakeId)
        t.fail("sources", "expected an array of take ids (integers >= 1)");
      take.sources.push_back(static_cast<int>(s.get<int64_t>()));
    }
    take.prompt = t.text("prompt");
    take.species = t.text("species");
    take.seed = t.unsignedInteger("seed");
    take.guidance = t.number("guidance");
    take.steps = static_cast<int>(t.integer("steps", 0, kMaxInt));
    if (!parseTakeStatus(t.text("status"), &take.status))
      t.fail("status", "expected new, accepted or rejected");
    take.track = static_cast<int>(t.integer("track", 0, kMaxInt));
    take.start_frame = static_cast<int>(t.integer("start_frame", 0, kMaxInt));
    take.motion = std::make_shared<const MotionClip>(decodeMotion(t));
    p.takes.push_back(std::move(take));
  }
  if (const auto it = j.find("draft"); it != j.end() && !it->is_null())
    p.draft = draftFromJson(*it, source);
  if (const std::string broken = validateProject(p); !broken.empty())
    throw ProjectFileError(source + ": " + broken);
  return p;
}

void saveProject(const std::filesystem::path& path, const Project& project) {
  if (const std::string broken = validateProject(project); !broken.empty())
    throw ProjectFileError(path.string() + ": not saved, the project breaks " + broken);
  std::string text;
  try {
    text = projectToJson(project).dump(1) + "\n";
  } catch (const nlohmann::json::exception& e) {  // validateProject should leave none
    throw ProjectFileError(path.string() + ": not saved (JSON: " + e.what() + ")");
  }
  writeFileAtomically(path, text);
}

Project loadProject(const std::filesystem::path& path) {
  const std::string text = readFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // bad syntax, bad UTF-8, a number overflow
    throw ProjectFileError(path.string() +
                           ": not a project file (JSON: " + shortenQuotedJsonText(e.what()) + ")");
  }
  return projectFromJson(j, path.string());
}

}  // namespace xmogen
