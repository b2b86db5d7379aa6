#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace xmogen {

namespace {

// The file a write to `path` must replace: `path` itself, or where its symbolic links lead (a
// rename over the link would put a new file in the link's place and leave the linked file as it
// was). A link that leads nowhere yet is followed too: the file is created where it points.
std::filesystem::path writeTarget(const std::filesystem::path& path) {
  std::filesystem::path target = path;
  for (int hops = 0; hops < 40; ++hops) {  // as the kernel's own limit on a chain of links
    std::error_code ec;
    if (!std::filesystem::is_symlink(target, ec)) return target;
    const std::filesystem::path next = std::filesystem::read_symlink(target, ec);
    if (ec) return target;
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  throw std::runtime_error(path.string() + ": too many levels of symbolic links");
}

// Flushes the folder's entry for a renamed file, so that the rename itself survives a crash.
void syncFolderOf(const std::filesystem::path& file) {
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the data itself is on disk already
  ::fsync(fd);
  ::close(fd);
}

// NAME.tmp.PID beside the target. A name near the file system's 255-byte limit would not take
// the suffix ("File name too long" for a name that is itself fine): its temporary file is named
// from its first 100 bytes instead; the rename still gives the full name.
std::filesystem::path temporaryFor(const std::filesystem::path& target) {
  const std::string suffix = ".tmp." + std::to_string(static_cast<long>(::getpid()));
  std::string name = target.filename().string();
  if (name.size() + suffix.size() > 255) name = name.substr(0, 100);
  return target.parent_path() / (name + suffix);
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path target = writeTarget(path);
  const std::filesystem::path tmp = temporaryFor(target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0)
    throw std::runtime_error(path.string() +
                             ": cannot create temporary file: " + std::strerror(errno));
  // A file replaced keeps its permissions (a private 0600 project stays private); a new one
  // gets the umask's.
  struct stat old {};
  if (::stat(target.c_str(), &old) == 0) ::fchmod(fd, old.st_mode & 07777);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(path.string() + ": write failed: " + why);
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path.string() + ": flush failed: " + why);
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path.string() + ": rename into place failed: " + why);
  }
  syncFolderOf(target);
}

std::string readFile(const std::filesystem::path& path) {
  // A folder opens like a file on Linux and reads as empty: a `--captions DIR` was taken as a
  // captions file without a line.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(path.string() + ": not a file (it is a folder)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path.string() + ": read failed");
  return ss.str();
}

}  // namespace xmogen
