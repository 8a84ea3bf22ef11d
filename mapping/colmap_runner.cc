#include "mapping/colmap_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>

#include "core/input_error.h"

extern char** environ;

namespace proca {
namespace {

// The executable `name` resolves to through PATH; empty if none. Resolved
// in the parent, so that the child only calls async-signal-safe functions.
std::string OnPath(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  std::string dirs(path);
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty() && ::access((dir + "/" + name).c_str(), X_OK) == 0) return dir + "/" + name;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

std::string LastLines(const std::filesystem::path& log, std::size_t n) {
  std::ifstream in(log);
  std::deque<std::string> last;
  for (std::string line; std::getline(in, line);) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last.push_back(line);
    if (last.size() > n) last.pop_front();
  }
  std::string out;
  for (const std::string& l : last) out += (out.empty() ? "" : " | ") + l;
  return out;
}

}  // namespace

std::string ColmapBinary() {
  const char* env = std::getenv("PROCA_COLMAP");
  return env != nullptr && *env != '\0' ? env : "colmap";
}

void RunColmap(const std::string& command, const std::vector<std::string>& args,
               const std::filesystem::path& log) {
  const std::string binary = ColmapBinary();
  const std::string executable = OnPath(binary);
  if (executable.empty()) {
    throw InputError("the COLMAP binary '" + binary +
                     "' was not found (install it with scripts/install-deps.sh, or set PROCA_COLMAP)");
  }
  std::vector<std::string> argv_s = {binary, command};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  // The log is written in place: a symlink planted there would be followed
  // out of the output folder.
  if (std::filesystem::is_symlink(log)) {
    throw InputError::InFile(log.string(), "is a symlink; proca writes COLMAP's log only to a file of its own");
  }
  // fork + execve rather than posix_spawn: the child must die with proca.
  // A COLMAP step orphaned by a killed proca would go on writing the
  // database that the re-run opens.
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError("cannot start '" + binary + "': " + std::strerror(errno));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // proca died before the prctl
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW, 0644);
    const int in = ::open("/dev/null", O_RDONLY);
    if (out < 0 || in < 0) ::_exit(126);
    ::dup2(out, STDOUT_FILENO);
    ::dup2(out, STDERR_FILENO);
    ::dup2(in, STDIN_FILENO);
    ::execve(executable.c_str(), argv.data(), environ);
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw InputError("waiting for colmap " + command + " failed");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  if (WIFEXITED(status) && WEXITSTATUS(status) >= 126 && !std::filesystem::exists(log)) {
    throw InputError("cannot start '" + binary + "' (cannot open its log " + log.string() + ")");
  }
  const std::string how = WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status))
                                            : "signal " + std::to_string(WTERMSIG(status));
  throw InputError("colmap " + command + " failed (" + how + "); " + log.string() + " ends: " + LastLines(log, 3));
}

}  // namespace proca
