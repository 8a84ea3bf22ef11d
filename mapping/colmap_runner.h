// Runs the colmap 3.8 binary as a subprocess, headless, with its output in
// a log file. A failure becomes one InputError line that quotes the end of
// COLMAP's log; a missing binary is named as such.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace proca {

// The binary: $PROCA_COLMAP if set, else `colmap` on PATH.
std::string ColmapBinary();

// `colmap <command> <args...>`; stdout and stderr go to `log`.
void RunColmap(const std::string& command, const std::vector<std::string>& args,
               const std::filesystem::path& log);

}  // namespace proca
