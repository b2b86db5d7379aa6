// Names derived from a user's file name fit the 255-byte limit (core/file_names.h).
#include <catch2/catch.hpp>

#include "core/file_names.h"
#include "core/utf8_text.h"

using namespace xmogen;

TEST_CASE("file names: a suffix is appended as is while the name fits", "[files]") {
  CHECK(fileNameWithSuffix("walk.json", ".autosave") == "walk.json.autosave");
  const std::string fits(246, 'a');
  CHECK(fileNameWithSuffix(fits, ".autosave") == fits + ".autosave");  // 255 bytes exactly
}

TEST_CASE("file names: a name without room is cut, tagged with its hash, and still fits",
          "[files]") {
  const std::string a = std::string(250, 'x') + "a.json", b = std::string(250, 'x') + "b.json";
  const std::string na = fileNameWithSuffix(a, ".autosave"),
                    nb = fileNameWithSuffix(b, ".autosave");
  CHECK(na.size() == kMaxFileNameBytes);
  CHECK(na.compare(na.size() - 9, 9, ".autosave") == 0);
  CHECK(na.substr(0, 200) == a.substr(0, 200));
  CHECK(na != nb);  // two names sharing the part kept get different tags
  CHECK(na == fileNameWithSuffix(a, ".autosave"));  // the same name finds the same file again
}

TEST_CASE("file names: a cut never splits a UTF-8 character", "[files]") {
  // 2-byte characters (é) throughout: a cut at an odd offset would leave half of one.
  std::string name;
  while (name.size() < 254) name += "\xc3\xa9";
  for (const std::string suffix : {".autosave", ".autosave.declined", ".declined.12"}) {
    const std::string n = fileNameWithSuffix(name, suffix);
    INFO(suffix);
    CHECK(n.size() <= kMaxFileNameBytes);
    CHECK(invalidUtf8Offset(n) == std::string::npos);
    CHECK(n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0);
  }
}
