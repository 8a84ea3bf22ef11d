#include "core/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/input_error.h"

namespace proca {

OutputLock::OutputLock(const std::filesystem::path& lock_file, const std::string& what) : path_(lock_file) {
  std::error_code ec;
  if (lock_file.has_parent_path()) std::filesystem::create_directories(lock_file.parent_path(), ec);
  // The lock file is removed when its holder lets go, so a run that opened
  // it just before may hold a removed file: retry until the locked file is
  // the one at the path.
  for (int attempt = 0; attempt < 100; ++attempt) {
    // O_CLOEXEC: child processes (COLMAP) must not inherit the lock.
    // O_NOFOLLOW: a symlink planted at the name is not followed out of --out.
    fd_ = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd_ < 0) {
      const int err = errno;
      throw InputError::InFile(lock_file.string(), err == ELOOP ? std::string("is a symlink; proca locks only a file "
                                                                              "of its own there")
                                                                : std::string("cannot create the lock file: ") +
                                                                      std::strerror(err));
    }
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
    struct stat held {}, named {};
    if (::fstat(fd_, &held) == 0 && ::lstat(lock_file.c_str(), &named) == 0 && held.st_dev == named.st_dev &&
        held.st_ino == named.st_ino) {
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  throw InputError::InFile(lock_file.string(), "cannot lock: the lock file keeps being replaced");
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
  if (fd_ < 0) return;
  // Removed while still held, so that no run is left holding a lock at the
  // path (see the constructor) and a finished or refused run leaves no file.
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace proca
