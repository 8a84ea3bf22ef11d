#include "core/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/input_error.h"

namespace proca {

OutputLock::OutputLock(const std::filesystem::path& lock_file, const std::string& what) {
  std::error_code ec;
  if (lock_file.has_parent_path()) std::filesystem::create_directories(lock_file.parent_path(), ec);
  // O_CLOEXEC: child processes (COLMAP) must not inherit the lock.
  fd_ = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError::InFile(lock_file.string(), std::string("cannot create the lock file: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw InputError(what + " is being written by another proca run (lock " + lock_file.string() +
                       "); wait for it to finish or choose another output");
    }
    throw InputError::InFile(lock_file.string(), std::string("cannot lock: ") + std::strerror(err));
  }
}

std::filesystem::path WithoutTrailingSeparators(const std::filesystem::path& path) {
  std::filesystem::path p = path;
  while (p.has_parent_path() && p.filename().empty() && p != p.root_path()) p = p.parent_path();
  return p;
}

std::filesystem::path LockFileBeside(const std::filesystem::path& output) {
  return WithoutTrailingSeparators(output).string() + ".lock";
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace proca
