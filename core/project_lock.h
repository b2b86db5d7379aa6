// One studio per project file: a second studio opening a project another one has open would
// save over its takes, and a save of either removes the other's autosave (found by review: both
// exit 0, one take lost, nothing said). The lock is an flock(2) on "FILE.lock" beside the
// project, so it ends with the process that holds it: a studio that crashed or was killed
// leaves no lock behind to refuse the next one.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace xmogen {

// FILE.lock beside the file `project` names (through symbolic links), shortened to fit.
std::filesystem::path lockPathFor(const std::filesystem::path& project);

// "PATH is open in another studio (HOLDER)": the one wording of a refusal, for every verb.
std::string openElsewhere(const std::filesystem::path& project, const std::string& holder);

class ProjectLock {
 public:
  // The lock of `project`, or nullopt when a live process holds it, with `holder` set to what
  // the holder wrote ("pid 1234"). A lock file that cannot be made at all (a read-only folder)
  // gives an unheld lock, not a refusal: no studio can save there either, and opening to look
  // must still work.
  static std::optional<ProjectLock> acquire(const std::filesystem::path& project,
                                            std::string* holder = nullptr);

  ProjectLock(ProjectLock&& other) noexcept;
  ProjectLock& operator=(ProjectLock&& other) noexcept;
  ProjectLock(const ProjectLock&) = delete;
  ProjectLock& operator=(const ProjectLock&) = delete;
  ~ProjectLock();  // releases it and removes the lock file

  const std::filesystem::path& project() const { return project_; }
  bool held() const { return fd_ >= 0; }

 private:
  ProjectLock(std::filesystem::path project, int fd, std::filesystem::path file = {});
  void release();
  std::filesystem::path project_;
  std::filesystem::path file_;  // the lock file it holds (empty when unheld)
  int fd_ = -1;
};

}  // namespace xmogen
