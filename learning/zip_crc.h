// Checks every stored member of a zip archive (a torch checkpoint) against
// the CRC-32 its central directory records: torch's reader does not, so a
// flipped byte in the weights would otherwise load silently. Private to
// learning/.
#pragma once

#include <filesystem>
#include <string>

namespace proca {

// Empty if every member matches its CRC (members compressed with another
// method than "stored" are not checked); else what is wrong, naming the
// member.
std::string ZipCrcProblem(const std::filesystem::path& archive);

}  // namespace proca
