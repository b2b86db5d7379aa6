// The studio never loses work through its own files: an autosave an earlier session left is not
// deleted by a save nor replaced by a second one, a project is not closed while its changes
// could not be autosaved, and a take named after a prompt with any characters saves.
#include <fcntl.h>
#include <linux/fs.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/project_autosave.h"
#include "core/project_lock.h"
#include "core/utf8_text.h"
#include "studio_fixtures.h"
#include "ui/studio_controller.h"

namespace xmogen::ui {
namespace {

namespace fs = std::filesystem;

// What a crashed session leaves beside `project`: an autosave with take 1 at `status`, newer
// than the project file, that nobody has answered for.
void leaveAutosave(const fs::path& project, TakeStatus status) {
  test::crashWithAutosave(project, status);
  REQUIRE(recoveryFor(project).has_value());
}

// Where the studio keeps an autosave aside: FILE.autosave.declined, then .declined.2, ...
fs::path declined(const fs::path& autosave, const std::string& suffix = "") {
  return autosave.string() + ".declined" + suffix;
}

}  // namespace

TEST_CASE("a save keeps an earlier session's unanswered autosave aside instead of deleting it",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_save");
  const fs::path project = test::writeProjectOf(dir, 1);
  leaveAutosave(project, TakeStatus::kRejected);
  const fs::path autosave = autosavePathFor(project);
  StudioController c(nullptr, project);
  c.open(project);
  c.setStatus(1, TakeStatus::kAccepted);
  c.save();
  c.flushWrites();
  CHECK(loadProject(project).takes[0].status == TakeStatus::kAccepted);
  CHECK_FALSE(fs::exists(autosave));  // the save removed its own project's autosave ...
  const fs::path kept = declined(autosave);
  REQUIRE(fs::exists(kept));  // ... after keeping the earlier session's aside
  CHECK(loadProject(kept).takes[0].status == TakeStatus::kRejected);

  // Save As elsewhere: the new path's own unanswered autosave is kept aside too.
  const fs::path other = test::writeProjectOf(dir / "other", 1);
  leaveAutosave(other, TakeStatus::kRejected);
  c.setStatus(1, TakeStatus::kNew);
  c.saveAs(other, /*replace_other=*/true);  // the user chose Replace
  c.flushWrites();
  CHECK(c.projectPath() == other);
  CHECK(loadProject(other).takes[0].status == TakeStatus::kNew);
  const fs::path other_kept = declined(autosavePathFor(other));
  REQUIRE(fs::exists(other_kept));
  CHECK(loadProject(other_kept).takes[0].status == TakeStatus::kRejected);
  fs::remove_all(dir);
}

TEST_CASE("a damaged autosave newer than the project is kept aside too, not deleted",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_damaged");
  const fs::path project = test::writeProjectOf(dir, 1);
  const fs::path autosave = autosavePathFor(project);
  writeFileAtomically(autosave, "{\"format\": \"xmogen-project\", \"takes\": [");  // cut short
  REQUIRE_FALSE(recoveryFor(project).has_value());  // not offered: it does not load
  StudioController c(nullptr, project);
  c.open(project);
  c.setStatus(1, TakeStatus::kAccepted);
  c.save();
  c.flushWrites();
  CHECK(loadProject(project).takes[0].status == TakeStatus::kAccepted);
  const fs::path kept = declined(autosave);
  REQUIRE(fs::exists(kept));  // mendable by hand, not gone
  CHECK(readFile(kept) == "{\"format\": \"xmogen-project\", \"takes\": [");
  fs::remove_all(dir);
}

TEST_CASE("an autosave kept aside never replaces one kept by an earlier session",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_declined");
  const fs::path project = test::writeProjectOf(dir, 1);
  const fs::path autosave = autosavePathFor(project);
  const TakeStatus statuses[] = {TakeStatus::kRejected, TakeStatus::kAccepted};
  for (TakeStatus status : statuses) {
    leaveAutosave(project, status);
    StudioController c(nullptr, project);
    c.open(project);
    c.declineRecovery(*c.recoveryOffer());
    // Project and autosave times must differ for the next round's autosave to be offered.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const fs::path first = declined(autosave), second = declined(autosave, ".2");
  REQUIRE(fs::exists(first));
  REQUIRE(fs::exists(second));
  CHECK(loadProject(first).takes[0].status == TakeStatus::kRejected);
  CHECK(loadProject(second).takes[0].status == TakeStatus::kAccepted);
  fs::remove_all(dir);
}

// A file name may be 255 bytes; FILE.autosave and FILE.autosave.declined add 9 and 18 to it. A
// project whose name fits but leaves no room for them must still be autosaved, recovered and
// saved: before, its autosave could not be written at all, or an earlier session's could not be
// kept aside and every save (Save As too) was refused.
TEST_CASE("a project whose name is near the 255-byte limit is autosaved, kept aside and saved",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_long");
  for (const size_t length : {size_t{240}, size_t{250}, size_t{255}}) {
    const std::string stem(length - 5, 'p');
    const fs::path project = dir / (stem + ".json");
    fs::rename(test::writeProjectOf(dir / "src", 1), project);
    REQUIRE(project.filename().string().size() == length);
    const fs::path autosave = autosavePathFor(project);
    CHECK(autosave.parent_path() == project.parent_path());
    CHECK(autosave.filename().string().size() <= 255);
    leaveAutosave(project, TakeStatus::kRejected);  // written, and offered at the next start
    REQUIRE(fs::exists(autosave));
    StudioController c(nullptr, project);
    c.open(project);
    c.setStatus(1, TakeStatus::kAccepted);
    c.save();
    c.flushWrites();
    INFO("a name of " << length << " bytes");
    CHECK_FALSE(c.unsaved());
    CHECK(loadProject(project).takes[0].status == TakeStatus::kAccepted);
    CHECK_FALSE(fs::exists(autosave));
    // The earlier session's autosave is kept aside under a name that fits, and says where.
    std::vector<fs::path> kept;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find("declined") != std::string::npos)
        kept.push_back(e.path());
    REQUIRE(kept.size() == 1);
    CHECK(loadProject(kept[0]).takes[0].status == TakeStatus::kRejected);
    bool said = false;
    for (const std::string& m : c.messages()) said = said || m.find(kept[0].string()) != m.npos;
    CHECK(said);
    fs::remove(kept[0]);
    fs::remove(project);
  }
  fs::remove_all(dir);
}

TEST_CASE("Save As onto another existing project is refused unless asked to replace it",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_replace");
  const fs::path mine = test::writeProjectOf(dir / "mine", 1);
  const fs::path other = test::writeProjectOf(dir / "other", 4);
  const std::string other_bytes = readFile(other);
  StudioController c(nullptr, mine);
  c.open(mine);
  c.setStatus(1, TakeStatus::kAccepted);
  // The History panel's one path field is also where a project to open is typed.
  CHECK(c.replacesOtherFile(other));
  c.saveAs(other);
  c.flushWrites();
  CHECK(readFile(other) == other_bytes);  // the other project's four takes are still there
  CHECK(c.projectPath() == mine);
  CHECK(c.unsaved());
  CHECK_THAT(c.messages().back(),
             Catch::Contains(other.string()) && Catch::Contains("exists and is not this project"));
  // Its own file, a spelling of it, a new name and where the last Save As went do not ask.
  CHECK_FALSE(c.replacesOtherFile(mine));
  CHECK_FALSE(c.replacesOtherFile(dir / "mine" / "." / mine.filename()));
  CHECK_FALSE(c.replacesOtherFile(dir / "new.json"));
  c.saveAs(other, /*replace_other=*/true);
  c.flushWrites();
  CHECK(c.projectPath() == other);
  CHECK(loadProject(other).takes.size() == 1);
  CHECK(loadProject(other).takes[0].status == TakeStatus::kAccepted);
  CHECK_FALSE(c.replacesOtherFile(other));
  fs::remove_all(dir);
}

// Found by review: two studios on one project each saved over the other's takes, and a save of
// one removed the other's autosave, all with exit 0. One studio per project file now.
TEST_CASE("a second studio on a project another has open is refused and writes nothing to it",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_locked");
  const fs::path project = test::writeProjectOf(dir, 1);
  const fs::path other = test::writeProjectOf(dir / "other", 2);
  StudioController first(nullptr, project);
  first.open(project);
  first.setStatus(1, TakeStatus::kAccepted);
  first.autosaveNow();
  first.flushWrites();
  const std::string project_bytes = readFile(project);
  const std::string autosave_bytes = readFile(autosavePathFor(project));

  StudioController second(nullptr, project);
  CHECK_THAT(second.lockConflict(), Catch::Contains(project.string()) &&
                                        Catch::Contains("open in another studio") &&
                                        Catch::Contains("pid "));
  second.open(project);
  CHECK_THAT(second.messages().back(),
             Catch::Contains("open: ") && Catch::Contains("open in another studio"));
  second.setStatus(1, TakeStatus::kRejected);  // its own document: the empty one
  second.autosaveNow();
  second.save();
  second.flushWrites();
  CHECK(readFile(project) == project_bytes);
  CHECK(readFile(autosavePathFor(project)) == autosave_bytes);  // the first's, untouched

  // A studio on another project can neither open this one nor Save As onto it.
  StudioController third(nullptr, other);
  third.open(other);
  third.open(project);
  CHECK(third.projectPath() == other);
  CHECK(third.project().takes.size() == 2);
  third.saveAs(project, /*replace_other=*/true);
  third.flushWrites();
  CHECK(readFile(project) == project_bytes);
  CHECK(third.projectPath() == other);
  // A Save As overtaken by another before its result came back lets go of its lock then.
  third.saveAs(dir / "abandoned.json");
  third.saveAs(other);
  third.flushWrites();
  CHECK(third.projectPath() == other);
  CHECK(ProjectLock::acquire(dir / "abandoned.json").has_value());
  // Another spelling of its own file is its own file, not "open in another studio".
  const size_t said = third.messages().size();
  third.saveAs(other.parent_path() / "." / other.filename());
  third.flushWrites();
  REQUIRE(third.messages().size() > said);
  CHECK(third.messages().back() ==
        "saved " + (other.parent_path() / "." / other.filename()).string());
  // Where it saves to a new name, the lock moves with it: the old name is free again.
  third.saveAs(dir / "renamed.json");
  third.flushWrites();
  CHECK(third.projectPath() == dir / "renamed.json");
  CHECK(ProjectLock::acquire(other).has_value());
  CHECK_FALSE(ProjectLock::acquire(dir / "renamed.json").has_value());
  fs::remove_all(dir);
}

namespace {

// Sets or clears the file's immutable flag (chattr +i): a rename of it then fails even for root,
// which is how an autosave that cannot be kept aside is made here. False where the file system
// or the user's capabilities do not allow it.
bool setImmutable(const fs::path& file, bool on) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  int flags = 0;
  bool ok = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  if (ok) {
    flags = on ? (flags | FS_IMMUTABLE_FL) : (flags & ~FS_IMMUTABLE_FL);
    ok = ::ioctl(fd, FS_IOC_SETFLAGS, &flags) == 0;
  }
  ::close(fd);
  return ok;
}

}  // namespace

// Found by review: when an earlier session's autosave could not be moved aside, every save was
// refused, Save As to another folder too, and this session's work could be kept nowhere.
TEST_CASE("an earlier autosave that cannot be kept aside stays, and saves still go ahead",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_stuck");
  const fs::path project = test::writeProjectOf(dir, 1);
  leaveAutosave(project, TakeStatus::kRejected);
  const fs::path autosave = autosavePathFor(project);
  if (!setImmutable(autosave, true)) {
    WARN(
        "skipped: cannot set the immutable flag here (needs CAP_LINUX_IMMUTABLE and ext4-like "
        "file systems), which this test uses to make a rename fail");
    fs::remove_all(dir);
    return;
  }
  const std::string earlier = readFile(autosave);
  {
    StudioController c(nullptr, project);
    c.open(project);
    c.setStatus(1, TakeStatus::kAccepted);
    c.autosaveNow();  // refused: it would replace the earlier work
    c.flushWrites();
    c.save();
    c.flushWrites();
    CHECK(loadProject(project).takes[0].status == TakeStatus::kAccepted);
    CHECK_FALSE(c.unsaved());
    // From here the file could be written over and removed: nothing of this session may. (The
    // project is newer than it now, so it no longer reads as unanswered; it is still not ours.)
    REQUIRE(setImmutable(autosave, false));
    c.setStatus(1, TakeStatus::kRejected);
    c.save();
    c.flushWrites();
    CHECK(loadProject(project).takes[0].status == TakeStatus::kRejected);
    CHECK(readFile(autosave) == earlier);
    c.setStatus(1, TakeStatus::kNew);
    c.autosaveNow();
    c.flushWrites();
    const fs::path elsewhere = dir / "elsewhere" / "p.json";
    fs::create_directories(elsewhere.parent_path());
    c.saveAs(elsewhere);
    c.flushWrites();
    CHECK(c.projectPath() == elsewhere);
    CHECK(loadProject(elsewhere).takes[0].status == TakeStatus::kNew);
    bool said = false;
    for (const std::string& m : c.messages())
      said = said || m.find(autosave.string() + ", stays where it is") != m.npos;
    CHECK(said);
  }
  CHECK(readFile(autosave) == earlier);  // neither replaced nor removed
  fs::remove_all(dir);
}

// Found by review: one bad value typed into a panel (Ctrl+click on a slider types any number)
// put a draft in the project that the file refuses (rule 7), and from then on every save and
// autosave failed, the takes with it.
TEST_CASE("a panel value the project file would refuse is not kept, and the takes still save",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_bad_draft");
  const fs::path project = test::writeProjectOf(dir, 1);
  StudioController c(nullptr, project);
  c.open(project);
  ProjectDraft good;
  good.prompt = "a tiger walks";
  good.guidance = 4.0;
  c.setRequestDraft(good);
  ProjectDraft bad = good;
  bad.guidance = std::nan("");
  c.setRequestDraft(bad);
  CHECK_THAT(c.messages().back(), Catch::Contains("not kept") && Catch::Contains("guidance"));
  const size_t said = c.messages().size();
  c.setRequestDraft(bad);  // the panel sends it every frame: said once
  CHECK(c.messages().size() == said);
  ProjectDraft huge = good;
  huge.bones = BoneLengths{};
  huge.bones->fill(1000.0);
  c.setRequestDraft(huge);
  CHECK_THAT(c.messages().back(), Catch::Contains("draft.bones"));
  // The panel still holds the bad guidance; a prompt typed meanwhile is kept all the same.
  ProjectDraft typed = bad;
  typed.prompt = "a tiger jumps";
  c.setRequestDraft(typed);
  CHECK(c.draft().prompt == "a tiger jumps");
  CHECK(c.draft().guidance == 4.0);
  c.setStatus(1, TakeStatus::kAccepted);
  c.save();
  c.flushWrites();
  CHECK_FALSE(c.unsaved());
  const Project saved = loadProject(project);
  CHECK(saved.takes[0].status == TakeStatus::kAccepted);
  REQUIRE(saved.draft);
  CHECK(saved.draft->guidance == 4.0);  // what it had before the bad values
  CHECK(saved.draft->prompt == "a tiger jumps");
  CHECK_FALSE(saved.draft->bones);
  fs::remove_all(dir);
}

TEST_CASE("a take is deleted and renamed as one undo step each, and links to it go with it",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_delete");
  Project p;
  for (int k = 0; k < 3; ++k) p.add(test::restTake("take " + std::to_string(k + 1), 40, k));
  p.takes[2].origin = TakeOrigin::kEdited;
  p.takes[2].sources = {2};  // take 3 was made from take 2
  p.selected_take = 2;
  p.mask = Mask{2, 5, 20};
  fs::create_directories(dir);
  saveProject(dir / "p.json", p);
  StudioController c(nullptr, dir / "p.json");
  c.open(dir / "p.json");
  REQUIRE(c.deleteTake(2));
  CHECK(c.project().takes.size() == 2);
  CHECK_FALSE(c.project().find(2));
  CHECK(c.project().find(3)->sources.empty());  // a project names only its own takes
  CHECK_FALSE(c.project().mask);
  CHECK(c.project().selected_take == 3);
  CHECK(c.history().undoLabel() == "delete take 2");
  c.save();
  c.flushWrites();
  CHECK(loadProject(dir / "p.json").takes.size() == 2);  // and the file is valid
  CHECK(c.undo());
  CHECK(c.project().takes.size() == 3);
  CHECK(c.project().find(3)->sources == std::vector<int>{2});
  CHECK(c.project().mask.has_value());

  CHECK(c.renameTake(1, "walk, final"));
  CHECK(c.project().find(1)->name == "walk, final");
  CHECK_FALSE(c.renameTake(1, "   "));
  CHECK_FALSE(c.renameTake(1, "caf\xe9"));
  CHECK_THAT(c.messages().back(), Catch::Contains("UTF-8"));
  CHECK_FALSE(c.deleteTake(99));
  CHECK(c.undo());
  CHECK(c.project().find(1)->name == "take 1");
  fs::remove_all(dir);
}

TEST_CASE("open refuses to close a project whose unsaved changes could not be autosaved",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_open");
  const fs::path a = test::writeProjectOf(dir / "a", 1), b = test::writeProjectOf(dir / "b", 2);
  // A folder where a's autosave would go: the autosave cannot be written (as on a full disk).
  // Older than the project, so that it is not an earlier session's work to keep aside.
  fs::create_directories(autosavePathFor(a));
  fs::last_write_time(autosavePathFor(a), fs::last_write_time(a) - std::chrono::hours(1));
  StudioController c(nullptr, a);
  c.open(a);
  c.setStatus(1, TakeStatus::kAccepted);
  c.open(b);
  CHECK(c.projectPath() == a);  // still open, with its change
  CHECK(c.project().takes.size() == 1);
  CHECK(c.project().takes[0].status == TakeStatus::kAccepted);
  CHECK(c.unsaved());
  REQUIRE_FALSE(c.messages().empty());
  CHECK(c.messageIsError(c.messages().size() - 1));
  CHECK_THAT(c.messages().back(), Catch::Contains("not opened") && Catch::Contains(a.string()));
  // Once the change is somewhere, the open goes ahead.
  fs::remove(autosavePathFor(a));
  c.open(b);
  CHECK(c.projectPath() == b);
  CHECK(c.project().takes.size() == 2);
  CHECK(loadProject(autosavePathFor(a)).takes[0].status == TakeStatus::kAccepted);
  fs::remove_all(dir);
}

TEST_CASE("a take named after a prompt with accents is cut between characters and saves",
          "[studio][controller]") {
  const auto dir = test::freshTempPath("studio_keeps_utf8");
  fs::create_directories(dir);
  StudioController c(test::openShippedModel(), dir / "p.json");
  GenerateRequest r;
  // "é" takes bytes 27 and 28: a name cut at 28 bytes would end inside it.
  r.prompt = "a person walks forward to t\xc3\xa9 door";
  r.species = "human";
  r.frames = 40;
  c.generate(r);
  c.waitForJobs();
  INFO((c.messages().empty() ? "" : c.messages().back()));
  REQUIRE(c.project().takes.size() == 1);
  const std::string& name = c.project().takes[0].name;
  CHECK(invalidUtf8Offset(name) == std::string::npos);
  CHECK(name == "a person walks forward to t\xc3\xa9...");
  c.save();
  c.flushWrites();
  CHECK_FALSE(c.unsaved());
  CHECK(loadProject(dir / "p.json").takes[0].name == name);
  fs::remove_all(dir);
}

}  // namespace xmogen::ui
