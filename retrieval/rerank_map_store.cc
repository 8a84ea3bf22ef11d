#include "retrieval/rerank_map_store.h"

#include <cstring>
#include <string>

#include <Eigen/Core>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {
namespace {

constexpr char kMagic[8] = {'P', 'R', 'O', 'C', 'A', 'R', 'M', '1'};
constexpr std::uint64_t kHeader = sizeof kMagic + 2 * sizeof(std::uint64_t);

std::uint64_t RowBytes(std::uint64_t cols) { return cols * sizeof(std::uint16_t) + sizeof(std::uint64_t); }

}  // namespace

RerankMapWriter::RerankMapWriter(const std::filesystem::path& path, std::uint64_t rows, std::uint64_t cols)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc), rows_(rows), cols_(cols) {
  if (!out_) throw InputError::InFile(path.string(), "cannot write");
  const std::uint64_t dims[2] = {rows, cols};
  out_.write(kMagic, sizeof kMagic);
  out_.write(reinterpret_cast<const char*>(dims), sizeof dims);
}

void RerankMapWriter::Append(const std::vector<float>& row) {
  if (row.size() != cols_ || written_ == rows_) {
    throw InputError::InFile(path_.string(), "a re-ranking map of " + std::to_string(row.size()) + " floats as row " +
                                                 std::to_string(written_) + " of " + std::to_string(rows_) + " x " +
                                                 std::to_string(cols_));
  }
  std::vector<std::uint16_t> half(cols_);
  for (std::size_t k = 0; k < cols_; ++k) half[k] = Eigen::numext::bit_cast<std::uint16_t>(Eigen::half(row[k]));
  const std::uint64_t sum = Fnv1a64(half.data(), half.size() * sizeof half[0]);
  out_.write(reinterpret_cast<const char*>(half.data()), static_cast<std::streamsize>(half.size() * sizeof half[0]));
  out_.write(reinterpret_cast<const char*>(&sum), sizeof sum);
  ++written_;
}

void RerankMapWriter::Finish() {
  out_.close();
  if (written_ != rows_ || !out_) {
    throw InputError::InFile(path_.string(), "writing the re-ranking maps failed after " + std::to_string(written_) +
                                                 " of " + std::to_string(rows_) + " rows");
  }
}

RerankMapStore::RerankMapStore(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw InputError::InFile(path.string(), "cannot open");
  char magic[sizeof kMagic];
  std::uint64_t dims[2];
  in_.read(magic, sizeof magic);
  in_.read(reinterpret_cast<char*>(dims), sizeof dims);
  if (!in_ || std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    throw InputError::InFile(path.string(), "not a proca re-ranking map file");
  }
  rows_ = dims[0];
  cols_ = dims[1];
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec || cols_ == 0 || rows_ > size / RowBytes(cols_) || size != kHeader + rows_ * RowBytes(cols_)) {
    throw InputError::InFile(path.string(), "truncated or corrupted (its size does not fit its header)");
  }
}

std::vector<float> RerankMapStore::Row(std::uint64_t i) const {
  if (i >= rows_) {
    throw InputError::InFile(path_.string(), "has " + std::to_string(rows_) + " re-ranking maps, row " +
                                                 std::to_string(i) + " was asked for; rebuild the index");
  }
  std::vector<std::uint16_t> half(cols_);
  std::uint64_t sum = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(kHeader + i * RowBytes(cols_)));
    in_.read(reinterpret_cast<char*>(half.data()), static_cast<std::streamsize>(half.size() * sizeof half[0]));
    in_.read(reinterpret_cast<char*>(&sum), sizeof sum);
    if (!in_) throw InputError::InFile(path_.string(), "cannot read re-ranking map " + std::to_string(i));
  }
  if (sum != Fnv1a64(half.data(), half.size() * sizeof half[0])) {
    throw InputError::InFile(path_.string(), "re-ranking map " + std::to_string(i) + ": checksum mismatch (corrupted)");
  }
  std::vector<float> row(cols_);
  for (std::size_t k = 0; k < cols_; ++k) row[k] = static_cast<float>(Eigen::half(Eigen::half_impl::raw_uint16_to_half(half[k])));
  return row;
}

}  // namespace proca
