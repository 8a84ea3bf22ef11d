// hloc's global descriptors: an HDF5 file with one group per image name (a
// name with '/' nests groups: `query` holding `img.jpg`), each holding a
// float32 dataset `global_descriptor` of shape (D,), as hloc's
// extract_features writes them and its pairs_from_retrieval reads them
// (docs/formats.md). HDF5 stays in the .cc.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace proca {

struct NamedDescriptor {
  std::string name;
  std::vector<float> descriptor;
};

// The HDF5 file's bytes, built in memory (HDF5's core driver), so that a
// caller writes it atomically beside its other outputs. Throws InputError
// (naming `path`, where it will go) for an empty or repeated name or
// descriptors of unequal length.
std::string HlocGlobalDescriptorsFile(const std::filesystem::path& path,
                                      const std::vector<NamedDescriptor>& descriptors);
// The same written to `path` under a temporary name, then renamed: whole or absent.
void WriteHlocGlobalDescriptors(const std::filesystem::path& path, const std::vector<NamedDescriptor>& descriptors);

// Every group holding a `global_descriptor`, by its full name, in HDF5's
// name order. Throws InputError naming the file for one that is not HDF5
// or a descriptor that is not one row of numbers.
std::vector<NamedDescriptor> ReadHlocGlobalDescriptors(const std::filesystem::path& path);

}  // namespace proca
