#include "core/bvh.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/quat.h"
#include "core/utf8_text.h"

namespace xmogen {

namespace {

constexpr int kMaxDepth = 256;
constexpr long kMaxFrames = 10000000;

struct Token {
  std::string_view text;
  int line;
};

std::vector<Token> tokenize(std::string_view text) {
  std::vector<Token> tokens;
  int line = 1;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
    } else {
      size_t j = i;
      while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      tokens.push_back({text.substr(i, j - i), line});
      i = j;
    }
  }
  return tokens;
}

class Parser {
 public:
  Parser(std::string_view text, std::string source)
      : tokens_(tokenize(text)), source_(std::move(source)) {}

  BvhFile parse() {
    expect("HIERARCHY");
    expect("ROOT");
    parseJoint(-1, 0, false);
    if (peekIs("ROOT"))
      fail(peek().line, "a second ROOT; exactly one skeleton per file is supported");
    expect("MOTION");
    expect("Frames:");
    const Token& frames_tok = next("a frame count after 'Frames:'");
    const double frames = number(frames_tok);
    if (frames != std::floor(frames) || frames < 1 || frames > kMaxFrames)
      fail(frames_tok.line, "Frames is " + std::string(frames_tok.text) +
                                ", expected a whole number from 1 to " +
                                std::to_string(kMaxFrames));
    bvh_.frames = static_cast<int>(frames);
    expect("Frame");
    expect("Time:");
    const Token& ft = next("a frame time after 'Frame Time:'");
    bvh_.frame_time_s = number(ft);
    // Capture runs at 1 fps or more; a larger figure is milliseconds written by mistake, and would
    // be resampled into millions of frames.
    if (!(bvh_.frame_time_s > 0 && bvh_.frame_time_s <= 1))
      fail(ft.line, "Frame Time is " + std::string(ft.text) +
                        ", expected seconds per frame in (0, 1] (0.0333333 for 30 fps)");
    bvh_.channels_per_frame = channel_count_;
    const size_t expected = static_cast<size_t>(bvh_.frames) * channel_count_;
    const size_t available = tokens_.size() - pos_;
    if (available != expected) {
      const int line = pos_ < tokens_.size() ? tokens_[pos_].line : ft.line;
      fail(line, "expected " + std::to_string(expected) + " motion values (" +
                     std::to_string(bvh_.frames) + " frames x " + std::to_string(channel_count_) +
                     " channels), found " + std::to_string(available));
    }
    bvh_.values.reserve(expected);
    while (pos_ < tokens_.size()) {
      const size_t k = bvh_.values.size();
      const Token& t = tokens_[pos_++];
      bvh_.values.push_back(storableNumber(t, [&] {
        return "motion value '" + std::string(t.text) + "' (frame " +
               std::to_string(k / channel_count_) + ", " + channel_labels_[k % channel_count_] +
               ")";
      }));
    }
    return std::move(bvh_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw std::runtime_error(source_ + ":" + std::to_string(line) + ": " + what);
  }
  const Token& peek() const {
    if (pos_ >= tokens_.size())
      fail(tokens_.empty() ? 1 : tokens_.back().line, "unexpected end of file");
    return tokens_[pos_];
  }
  bool peekIs(std::string_view s) const { return pos_ < tokens_.size() && tokens_[pos_].text == s; }
  const Token& next(const std::string& what) {
    if (pos_ >= tokens_.size())
      fail(tokens_.empty() ? 1 : tokens_.back().line, "unexpected end of file, expected " + what);
    return tokens_[pos_++];
  }
  void expect(std::string_view word) {
    const Token& t = next("'" + std::string(word) + "'");
    if (t.text != word)
      fail(t.line, "expected '" + std::string(word) + "', found '" + std::string(t.text) + "'");
  }
  double number(const Token& t) const {
    const std::string s(t.text);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || errno == ERANGE)
      fail(t.line, "expected a number, found '" + s + "'");
    return v;
  }
  // A number that ends up in a clip: joint positions are stored as float32, so a value that is
  // finite as a double but beyond float range (1e300) would become inf or NaN after the import.
  // `field` names the value for the message; it is only built on failure (a file holds millions).
  template <class Field>
  double storableNumber(const Token& t, const Field& field) const {
    const double v = number(t);
    if (!std::isfinite(v)) fail(t.line, field() + " is not finite");
    if (std::abs(v) > std::numeric_limits<float>::max())
      fail(t.line, field() + " is outside the float32 range (|v| <= 3.4e38)");
    return v;
  }
  Vec3 offset(const std::string& joint_name) {
    expect("OFFSET");
    Vec3 v;
    for (double* c : {&v.x, &v.y, &v.z}) {
      const Token& t = next("three OFFSET values");
      *c = storableNumber(
          t, [&] { return "OFFSET value '" + std::string(t.text) + "' of '" + joint_name + "'"; });
    }
    return v;
  }

  void parseJoint(int parent, int depth, bool end_site) {
    if (depth > kMaxDepth)
      fail(peek().line, "hierarchy nested deeper than " + std::to_string(kMaxDepth));
    BvhJoint joint;
    joint.parent = parent;
    joint.end_site = end_site;
    const int line = peek().line;
    if (end_site) {
      expect("Site");
      joint.name = bvh_.joints[parent].name + "_End";
    } else {
      // The name is every token up to '{' on this line (names with spaces occur).
      while (!peekIs("{") && peek().line == line) {
        if (!joint.name.empty()) joint.name += ' ';
        joint.name += std::string(next("a joint name").text);
      }
      if (joint.name.empty()) fail(line, "joint without a name");
      if (!names_.insert(joint.name).second)
        fail(line, "joint name '" + joint.name + "' appears twice");
    }
    expect("{");
    joint.offset = offset(joint.name);
    joint.first_channel = channel_count_;
    if (!end_site && peekIs("CHANNELS")) {
      const Token& kw = next("CHANNELS");
      const Token& n_tok = next("a channel count");
      const double n = number(n_tok);
      if (n != std::floor(n) || n < 0 || n > 6)
        fail(n_tok.line, "CHANNELS count " + std::string(n_tok.text) + ", expected 0 to 6");
      std::set<BvhChannel> seen;
      for (int i = 0; i < static_cast<int>(n); ++i) {
        const Token& c = next("a channel name");
        BvhChannel ch;
        if (c.text == "Xposition")
          ch = BvhChannel::kXposition;
        else if (c.text == "Yposition")
          ch = BvhChannel::kYposition;
        else if (c.text == "Zposition")
          ch = BvhChannel::kZposition;
        else if (c.text == "Xrotation")
          ch = BvhChannel::kXrotation;
        else if (c.text == "Yrotation")
          ch = BvhChannel::kYrotation;
        else if (c.text == "Zrotation")
          ch = BvhChannel::kZrotation;
        else
          fail(c.line, "CHANNELS of '" + joint.name + "' lists " +
                           std::to_string(static_cast<int>(n)) + " channels but '" +
                           std::string(c.text) + "' is not one of X/Y/Zposition, X/Y/Zrotation");
        if (!seen.insert(ch).second)
          fail(c.line, "channel " + std::string(c.text) + " appears twice in '" + joint.name + "'");
        joint.channels.push_back(ch);
        channel_labels_.push_back(joint.name + " " + std::string(c.text));
      }
      (void)kw;
      channel_count_ += static_cast<int>(n);
    }
    const int index = static_cast<int>(bvh_.joints.size());
    bvh_.joints.push_back(joint);
    while (true) {
      const Token& t = next("'}' closing '" + joint.name + "'");
      if (t.text == "}") break;
      if (end_site)
        fail(t.line, "End Site of '" + bvh_.joints[parent].name + "' may only hold an OFFSET");
      if (t.text == "JOINT") {
        parseJoint(index, depth + 1, false);
      } else if (t.text == "End") {
        parseJoint(index, depth + 1, true);
      } else {
        fail(t.line, "expected JOINT, End Site or '}' in '" + joint.name + "', found '" +
                         std::string(t.text) + "'");
      }
    }
  }

  std::vector<Token> tokens_;
  size_t pos_ = 0;
  std::string source_;
  BvhFile bvh_;
  std::set<std::string> names_;
  int channel_count_ = 0;
  std::vector<std::string> channel_labels_;  // "Hips Xposition", one per channel of a frame
};

}  // namespace

int BvhFile::find(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

BvhFile parseBvh(std::string_view text, const std::string& source_name) {
  return Parser(text, source_name).parse();
}

BvhFile readBvh(const std::filesystem::path& path) {
  std::string text = readFile(path);
  dropUtf8Bom(&text);  // an editor on Windows may have saved one
  return parseBvh(text, path.string());
}

std::vector<Vec3> bvhGlobalPositions(const BvhFile& bvh, int frame) {
  const size_t n = bvh.joints.size();
  std::vector<Vec3> pos(n);
  std::vector<Quat> rot(n);
  const double* values = bvh.frame(frame);
  for (size_t i = 0; i < n; ++i) {
    const BvhJoint& j = bvh.joints[i];
    Vec3 t = j.offset;
    Quat r;
    for (size_t c = 0; c < j.channels.size(); ++c) {
      const double v = values[j.first_channel + c];
      switch (j.channels[c]) {
        case BvhChannel::kXposition:
          t.x = v;
          break;
        case BvhChannel::kYposition:
          t.y = v;
          break;
        case BvhChannel::kZposition:
          t.z = v;
          break;
        case BvhChannel::kXrotation:
          r = r * axisRotation(0, degToRad(v));
          break;
        case BvhChannel::kYrotation:
          r = r * axisRotation(1, degToRad(v));
          break;
        case BvhChannel::kZrotation:
          r = r * axisRotation(2, degToRad(v));
          break;
      }
    }
    if (j.parent < 0) {
      pos[i] = t;
      rot[i] = r;
    } else {
      pos[i] = pos[j.parent] + rot[j.parent].rotate(t);
      rot[i] = rot[j.parent] * r;
    }
  }
  return pos;
}

std::vector<Vec3> bvhRestPositions(const BvhFile& bvh) {
  std::vector<Vec3> pos(bvh.joints.size());
  for (size_t i = 0; i < bvh.joints.size(); ++i) {
    const BvhJoint& j = bvh.joints[i];
    pos[i] = j.parent < 0 ? Vec3{} : pos[j.parent] + j.offset;
  }
  return pos;
}

}  // namespace xmogen
