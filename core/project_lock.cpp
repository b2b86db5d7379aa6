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
  return project.parent_path() / fileNameWithSuffix(project.filename().string(), ".lock");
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
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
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
      return ProjectLock(project, fd);
    }
    ::close(fd);  // the file was replaced meanwhile
  }
  return ProjectLock(project, -1);
}

ProjectLock::ProjectLock(fs::path project, int fd) : project_(std::move(project)), fd_(fd) {}

ProjectLock::ProjectLock(ProjectLock&& other) noexcept
    : project_(std::move(other.project_)), fd_(other.fd_) {
  other.fd_ = -1;
}

ProjectLock& ProjectLock::operator=(ProjectLock&& other) noexcept {
  if (this != &other) {
    release();
    project_ = std::move(other.project_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

ProjectLock::~ProjectLock() { release(); }

void ProjectLock::release() {
  if (fd_ < 0) return;
  // Removed while still held, so that no other studio can be holding it when it goes.
  std::error_code ec;
  fs::remove(lockPathFor(project_), ec);
  ::close(fd_);
  fd_ = -1;
}

}  // namespace xmogen
