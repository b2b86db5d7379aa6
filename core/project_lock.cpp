#include "core/project_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include "core/file_names.h"

namespace xmogen {

namespace fs = std::filesystem;

fs::path lockPathFor(const fs::path& project) {
  // Of the file itself: "./p.json", its absolute path and a symbolic link to it are one project,
  // with one lock.
  std::error_code ec;
  fs::path file = fs::weakly_canonical(project, ec);
  if (ec || file.filename().empty()) file = project;
  return file.parent_path() / fileNameWithSuffix(file.filename().string(), ".lock");
}

std::string openElsewhere(const fs::path& project, const std::string& holder) {
  return project.string() + " is open in another studio (" + holder + ")";
}

namespace {

std::string readHolder(int fd) {
  char buf[64] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.empty() ? "another process" : s;
}

}  // namespace

std::optional<ProjectLock> ProjectLock::acquire(const fs::path& project, std::string* holder) {
  const fs::path path = lockPathFor(project);
  // A holder removes the file when it lets go, so the file locked here may have been removed
  // (and another made in its place) between open and flock: then try again on the new one.
  for (int attempt = 0; attempt < 8; ++attempt) {
    int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    // Another user's lock file (0644): flock needs no write access, only the holder's name does.
    if (fd < 0 && errno == EACCES) fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return ProjectLock(project, -1);  // no lock can be made there (see the header)
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const bool busy = errno == EWOULDBLOCK;
      if (busy && holder) *holder = readHolder(fd);
      ::close(fd);
      if (busy) return std::nullopt;
      return ProjectLock(project, -1);  // a file system without flock: as a read-only folder
    }
    struct stat locked {
    }, now{};
    if (::fstat(fd, &locked) == 0 && ::stat(path.c_str(), &now) == 0 &&
        locked.st_ino == now.st_ino && locked.st_dev == now.st_dev) {
      const std::string pid = "pid " + std::to_string(static_cast<long>(::getpid())) + "\n";
      if (::ftruncate(fd, 0) == 0) {
        const ssize_t written = ::pwrite(fd, pid.data(), pid.size(), 0);
        (void)written;  // the holder's name is for the message only
      }
      return ProjectLock(project, fd, path);
    }
    ::close(fd);  // the file was replaced meanwhile
  }
  return ProjectLock(project, -1);
}

ProjectLock::ProjectLock(fs::path project, int fd, fs::path file)
    : project_(std::move(project)), file_(std::move(file)), fd_(fd) {}

ProjectLock::ProjectLock(ProjectLock&& other) noexcept
    : project_(std::move(other.project_)), file_(std::move(other.file_)), fd_(other.fd_) {
  other.fd_ = -1;
}

ProjectLock& ProjectLock::operator=(ProjectLock&& other) noexcept {
  if (this != &other) {
    release();
    project_ = std::move(other.project_);
    file_ = std::move(other.file_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

ProjectLock::~ProjectLock() { release(); }

void ProjectLock::release() {
  if (fd_ < 0) return;
  // Removed while still held, so that no other studio can be holding it when it goes; and only
  // when the name is still this lock's file (one removed by hand and made again by another
  // studio is that studio's).
  struct stat held {
  }, now{};
  if (::fstat(fd_, &held) == 0 && ::stat(file_.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
      held.st_dev == now.st_dev) {
    std::error_code ec;
    fs::remove(file_, ec);
  }
  ::close(fd_);
  fd_ = -1;
}

}  // namespace xmogen
