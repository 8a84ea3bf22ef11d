#include "learning/zip_crc.h"

#include <array>
#include <cstdint>
#include <cstring>

#include "core/text_io.h"

namespace proca {
namespace {

std::uint32_t Crc32(const unsigned char* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Little-endian fields of the zip format, read within bounds.
class Bytes {
 public:
  explicit Bytes(const std::string& s) : p_(reinterpret_cast<const unsigned char*>(s.data())), n_(s.size()) {}
  bool Has(std::uint64_t at, std::uint64_t len) const { return at <= n_ && len <= n_ - at; }
  std::uint64_t Get(std::uint64_t at, int len) const {
    std::uint64_t v = 0;
    for (int i = len - 1; i >= 0; --i) v = (v << 8) | p_[at + i];
    return v;
  }
  const unsigned char* At(std::uint64_t at) const { return p_ + at; }
  std::uint64_t size() const { return n_; }

 private:
  const unsigned char* p_;
  std::uint64_t n_;
};

}  // namespace

std::string ZipCrcProblem(const std::filesystem::path& archive) {
  const std::string data = ReadWholeFile(archive);
  const Bytes b(data);
  // The end-of-central-directory record, searched back from the end (it
  // may be followed by a comment of up to 65,535 bytes).
  std::uint64_t eocd = b.size();
  for (std::uint64_t at = b.size() >= 22 ? b.size() - 22 : 0; b.size() >= 22; --at) {
    if (b.Get(at, 4) == 0x06054b50) {
      eocd = at;
      break;
    }
    if (at == 0 || b.size() - at > 22 + 65535) break;
  }
  if (eocd == b.size()) return "no zip directory (cut short?)";
  std::uint64_t entries = b.Get(eocd + 10, 2), cd = b.Get(eocd + 16, 4);
  if ((entries == 0xFFFF || cd == 0xFFFFFFFF) && eocd >= 20 && b.Get(eocd - 20, 4) == 0x07064b50) {
    const std::uint64_t z = b.Get(eocd - 20 + 8, 8);  // the zip64 end record
    if (!b.Has(z, 56) || b.Get(z, 4) != 0x06064b50) return "a broken zip64 directory";
    entries = b.Get(z + 32, 8);
    cd = b.Get(z + 48, 8);
  }
  std::uint64_t at = cd;
  for (std::uint64_t e = 0; e < entries; ++e) {
    if (!b.Has(at, 46) || b.Get(at, 4) != 0x02014b50) return "a broken zip directory";
    const std::uint64_t method = b.Get(at + 10, 2), crc = b.Get(at + 16, 4);
    std::uint64_t size = b.Get(at + 20, 4), local = b.Get(at + 42, 4);
    const std::uint64_t name_len = b.Get(at + 28, 2), extra_len = b.Get(at + 30, 2), comment_len = b.Get(at + 32, 2);
    if (!b.Has(at + 46, name_len + extra_len)) return "a broken zip directory";
    const std::string name(reinterpret_cast<const char*>(b.At(at + 46)), name_len);
    // Sizes and offsets past 32 bits are in the zip64 extra field, in order.
    const std::uint64_t usize_field = b.Get(at + 24, 4);
    for (std::uint64_t x = at + 46 + name_len; x + 4 <= at + 46 + name_len + extra_len;) {
      const std::uint64_t id = b.Get(x, 2), len = b.Get(x + 2, 2);
      if (id == 0x0001) {
        std::uint64_t f = x + 4;
        if (usize_field == 0xFFFFFFFF) f += 8;
        if (size == 0xFFFFFFFF) size = b.Get(f, 8), f += 8;
        if (local == 0xFFFFFFFF) local = b.Get(f, 8);
      }
      x += 4 + len;
    }
    if (!b.Has(local, 30) || b.Get(local, 4) != 0x04034b50) return "member " + name + " has no local header";
    const std::uint64_t start = local + 30 + b.Get(local + 26, 2) + b.Get(local + 28, 2);
    if (!b.Has(start, size)) return "member " + name + " is cut short";
    if (method == 0 && Crc32(b.At(start), size) != crc) return "member " + name + " fails its CRC";
    at += 46 + name_len + extra_len + comment_len;
  }
  return "";
}

}  // namespace proca
