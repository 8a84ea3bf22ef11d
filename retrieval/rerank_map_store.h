// The references' re-ranking maps (view_shift.h, BandColumns) kept with an
// index (`proca index --rerank-maps`), so that `--rerank` reads a
// candidate's map instead of encoding its image again: one row of half
// floats per reference, in the index's order, each row followed by its own
// FNV-1a checksum so that a row is read and checked alone. Half precision
// halves the file (about 98 KB a reference at 384 px); the columns are unit
// vectors, whose entries keep 11 significant bits: the re-ranked recall of
// the demo's slice 4 is the same as with the maps computed in float.
// Private to proca_retrieval.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <vector>

namespace proca {

class RerankMapWriter {
 public:
  // Starts `path` (created or truncated) for `rows` rows of `cols` floats.
  RerankMapWriter(const std::filesystem::path& path, std::uint64_t rows, std::uint64_t cols);
  void Append(const std::vector<float>& row);
  // Throws InputError unless every row was appended and the file is written.
  void Finish();

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::uint64_t rows_, cols_, written_ = 0;
};

class RerankMapStore {
 public:
  // Throws InputError for a file that is missing, is not a store, or whose
  // size disagrees with its header (truncated).
  explicit RerankMapStore(const std::filesystem::path& path);
  std::uint64_t rows() const { return rows_; }
  std::uint64_t cols() const { return cols_; }
  // Row `i` as floats; throws InputError for a row out of range or one whose
  // checksum fails. Safe to call from several threads.
  std::vector<float> Row(std::uint64_t i) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::uint64_t rows_ = 0, cols_ = 0;
  mutable std::mutex mutex_;
  mutable std::ifstream in_;
};

}  // namespace proca
