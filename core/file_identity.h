// Rule 1 of docs/formats.md: an output never overwrites an input. Paths are
// compared by what they are on disk (device and inode, symlinks followed),
// not by spelling, so "a/../b", a symlink and a hard link to one file all
// count as that file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace proca {

// A path and what it is to the command, for messages ("--map's map store").
struct NamedPath {
  std::filesystem::path path;
  std::string what;
};

// Whether `a` and `b` are one file or folder on disk (false if either is missing).
bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b);

// Throws InputError, naming both paths, if an output would destroy or
// change an input: the output is the input (or a link to it), lies inside
// an input folder (whose every file may be read: an index, an image folder,
// a dataset), or is a folder that holds an input. Inputs that do not exist
// are skipped (reading them fails with its own message). A symlink at an
// output is followed to where the write would land, even if dangling.
void CheckOutputsAreNotInputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

// Throws InputError, naming both options, if two outputs would be written
// to one place (`--out F --descriptors F`: the second would replace the
// first). Compared by where they land (symlinks followed, "a/../b" as b),
// whether or not they exist yet.
void CheckOutputsDiffer(const std::vector<NamedPath>& outputs);

}  // namespace proca
