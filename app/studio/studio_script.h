// `xmogen-studio --script FILE`: a plain text file, one command a line ('#' starts a comment),
// that drives the controller and the panels' fields as a user would (README, "The studio",
// lists the commands). The whole file is checked when it is loaded (unknown commands, missing
// or malformed arguments), so a typo fails before anything is generated; each error names the
// file and the line: "walk.script:7: unknown command 'genrate'".
//
// Jobs run in the background as in the window: `wait` renders frames until they are done, then
// fails on the errors they reported ("walk.script:4: generate: no such species ..."). The script
// ends with an implicit wait, so an export at its end is written before the studio quits.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/studio/studio_host.h"

namespace xmogen::studio {

// "FILE:LINE: what went wrong" (or "FILE: ..." when the file cannot be read).
struct ScriptError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ScriptCommand {
  int line = 0;                   // 1-based line in the file
  std::string name;               // "generate", "mask", ...
  std::vector<std::string> args;  // whitespace-separated, "double quotes" keep spaces
  std::string rest;               // everything after the name, trimmed (prompts, names)
};

class StudioScript {
 public:
  // Reads and checks `file`; throws ScriptError naming it and the line.
  static StudioScript load(const std::filesystem::path& file);
  // The same from text (tests); `source` names it in errors.
  static StudioScript parse(const std::string& text, const std::string& source);

  const std::vector<ScriptCommand>& commands() const { return commands_; }
  const std::string& source() const { return source_; }

  // Runs every command on `host` in order; throws ScriptError at the first that fails. The
  // controller's messages are printed to stdout as they come ("studio: generated 1 take(s)").
  void run(StudioHost& host) const;

 private:
  std::string source_;
  std::vector<ScriptCommand> commands_;
};

// The names the script's `key` command knows ("CTRL+Z", "SHIFT+SPACE", "LEFT", "F"...), as
// GLFW codes; false for a name it does not know.
bool parseKeyChord(const std::string& chord, int* glfw_key, bool* ctrl, bool* shift);

}  // namespace xmogen::studio
