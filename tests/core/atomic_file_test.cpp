// core/atomic_file.h: a write replaces the file whole or not at all, goes where a symbolic link
// leads (the link stays a link), and keeps the replaced file's permissions.
#include "core/atomic_file.h"

#include <sys/stat.h>

#include <filesystem>

#include <catch2/catch.hpp>

#include "test_paths.h"

using namespace xmogen;
namespace fs = std::filesystem;

namespace {

unsigned modeOf(const fs::path& p) {
  struct stat st {};
  REQUIRE(::stat(p.c_str(), &st) == 0);
  return st.st_mode & 07777;
}

}  // namespace

TEST_CASE("atomic write: through a symbolic link the linked file is replaced, the link kept",
          "[atomic_file]") {
  const fs::path dir = test::freshTempPath("atomic_file_link");
  fs::create_directories(dir / "shared");
  writeFileAtomically(dir / "shared" / "real.json", "old");
  fs::create_symlink("shared/real.json", dir / "link.json");  // relative, as users make them
  writeFileAtomically(dir / "link.json", "new");
  CHECK(fs::is_symlink(dir / "link.json"));
  CHECK(readFile(dir / "shared" / "real.json") == "new");
  // A chain of links, and one that leads to a file not made yet.
  fs::create_symlink(dir / "link.json", dir / "link2.json");
  writeFileAtomically(dir / "link2.json", "newer");
  CHECK(readFile(dir / "shared" / "real.json") == "newer");
  fs::create_symlink("shared/later.json", dir / "dangling.json");
  writeFileAtomically(dir / "dangling.json", "made");
  CHECK(fs::is_symlink(dir / "dangling.json"));
  CHECK(readFile(dir / "shared" / "later.json") == "made");
  // No temporary file left anywhere.
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files += fs::is_regular_file(fs::symlink_status(e.path()));
  CHECK(files == 2);
  // A loop of links is refused, naming the path.
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  CHECK_THROWS_WITH(writeFileAtomically(dir / "loop_a", "x"), Catch::Contains("loop_a"));
  fs::remove_all(dir);
}

TEST_CASE("atomic write: a replaced file keeps its permissions", "[atomic_file]") {
  const fs::path dir = test::freshTempPath("atomic_file_mode");
  fs::create_directories(dir);
  const fs::path p = dir / "private.json";
  writeFileAtomically(p, "one");
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
  writeFileAtomically(p, "two");
  CHECK(readFile(p) == "two");
  CHECK(modeOf(p) == 0600);
  fs::permissions(p, fs::perms::owner_all | fs::perms::group_read);
  writeFileAtomically(p, "three");
  CHECK(modeOf(p) == 0740);
  fs::remove_all(dir);
}

TEST_CASE("atomic write: a name of 250 bytes, too long for NAME.tmp.PID, is written",
          "[atomic_file]") {
  const fs::path dir = test::freshTempPath("atomic_file_long");
  fs::create_directories(dir);
  const fs::path p = dir / (std::string(246, 'n') + ".glb");
  writeFileAtomically(p, "one");
  writeFileAtomically(p, "two");  // replaced, through a temporary of a shorter name
  CHECK(readFile(p) == "two");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);  // no temporary left beside it
  fs::remove_all(dir);
}
