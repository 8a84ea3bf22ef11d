// An exclusive lock on an output (a map folder, an index, a localization
// log), so that a second proca run writing the same output is refused
// instead of mixing its files with the first's. flock(2) on a lock file:
// the kernel releases it when the holder exits, however it exits; the file
// is removed when the holder lets go (a killed run leaves it, empty and
// unlocked, for the next run to take).
#pragma once

#include <filesystem>
#include <string>

namespace proca {

class OutputLock {
 public:
  // Creates `lock_file` (and its folder) if needed and locks it. Throws
  // InputError naming `what` when another process holds the lock.
  OutputLock(const std::filesystem::path& lock_file, const std::string& what);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

// `path` without trailing separators ("idx/" -> "idx"), so that names
// derived from it (idx.partial, idx.lock) land beside it, not inside.
std::filesystem::path WithoutTrailingSeparators(const std::filesystem::path& path);
// OUTPUT.lock beside an output file or folder (a trailing '/' ignored).
std::filesystem::path LockFileBeside(const std::filesystem::path& output);

}  // namespace proca
