#include "retrieval/float_matrix_io.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {
namespace {

constexpr char kMagic[8] = {'P', 'R', 'O', 'C', 'A', 'F', 'M', '1'};

}  // namespace

void WriteFloatMatrix(const std::filesystem::path& path, const FloatMatrix& m) {
  std::string bytes(kMagic, sizeof kMagic);
  const std::uint64_t dims[2] = {m.rows, m.cols};
  bytes.append(reinterpret_cast<const char*>(dims), sizeof dims);
  bytes.append(reinterpret_cast<const char*>(m.data.data()), m.data.size() * sizeof(float));
  const std::uint64_t sum = Fnv1a64(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  WriteFileAtomically(path, bytes);
}

FloatMatrix ReadFloatMatrix(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError::InFile(path.string(), "cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t header = sizeof kMagic + 2 * sizeof(std::uint64_t);
  if (bytes.size() < header + sizeof(std::uint64_t) || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw InputError::InFile(path.string(), "not a proca parameter file");
  }
  FloatMatrix m;
  std::uint64_t dims[2];
  std::memcpy(dims, bytes.data() + sizeof kMagic, sizeof dims);
  m.rows = dims[0];
  m.cols = dims[1];
  if (m.cols != 0 && m.rows > (bytes.size() / sizeof(float)) / m.cols) {
    throw InputError::InFile(path.string(), "truncated");
  }
  const std::size_t payload = m.rows * m.cols * sizeof(float);
  if (bytes.size() != header + payload + sizeof(std::uint64_t)) throw InputError::InFile(path.string(), "truncated");
  std::uint64_t sum;
  std::memcpy(&sum, bytes.data() + header + payload, sizeof sum);
  if (sum != Fnv1a64(bytes.data(), header + payload)) throw InputError::InFile(path.string(), "checksum mismatch (corrupted)");
  m.data.resize(m.rows * m.cols);
  if (payload > 0) std::memcpy(m.data.data(), bytes.data() + header, payload);  // an empty vector's data() may be null
  return m;
}

}  // namespace proca
