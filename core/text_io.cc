#include "core/text_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <cmath>
#include <sstream>
#include <system_error>

#include "core/input_error.h"

namespace proca {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

void SplitFields(std::string_view line, std::vector<std::string_view>* fields) {
  fields->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > begin) fields->push_back(line.substr(begin, i - begin));
  }
}

}  // namespace

TextRecordReader::TextRecordReader(const std::filesystem::path& path)
    : path_(path.string()), in_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError::InFile(path_, "is a directory, expected a text file");
  }
  if (!in_) throw InputError::InFile(path_, "cannot open for reading");
}

bool TextRecordReader::Next() {
  while (NextLine()) {
    if (!fields_.empty() && fields_.front().front() != '#') return true;
  }
  return false;
}

bool TextRecordReader::NextLine() {
  if (std::getline(in_, line_)) {
    // A UTF-8 byte order mark (editors on Windows write one) is not part of the first field.
    if (line_number_ == 0 && line_.rfind("\xEF\xBB\xBF", 0) == 0) line_.erase(0, 3);
    ++line_number_;
    SplitFields(line_, &fields_);
    return true;
  }
  if (in_.bad()) throw InputError::InFile(path_, "read error");
  fields_.clear();
  return false;
}

void TextRecordReader::Fail(const std::string& message) const {
  throw InputError::AtLine(path_, line_number_, message);
}

void TextRecordReader::ExpectFields(std::size_t n, std::string_view format) const {
  if (fields_.size() != n) {
    Fail("expected " + std::to_string(n) + " fields (" + std::string(format) + "), got " +
         std::to_string(fields_.size()));
  }
}

void TextRecordReader::ExpectAtLeastFields(std::size_t n, std::string_view format) const {
  if (fields_.size() < n) {
    Fail("expected at least " + std::to_string(n) + " fields (" + std::string(format) +
         "), got " + std::to_string(fields_.size()));
  }
}

double TextRecordReader::Double(std::size_t i, std::string_view what) const {
  const std::string_view s = Field(i);
  double value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) {
    Fail(std::string(what) + " is not a number: '" + std::string(s) + "'");
  }
  if (!std::isfinite(value)) Fail(std::string(what) + " is not finite: '" + std::string(s) + "'");
  return value;
}

std::int64_t TextRecordReader::Int(std::size_t i, std::string_view what) const {
  const std::string_view s = Field(i);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) {
    Fail(std::string(what) + " is not an integer: '" + std::string(s) + "'");
  }
  return value;
}

bool IsValidUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > text.size() || (n == 2 && c < 0xC2)) return false;
    std::uint32_t cp = n == 1 ? c : c & (0x7F >> n);
    for (std::size_t k = 1; k < n; ++k) {
      const auto d = static_cast<unsigned char>(text[i + k]);
      if ((d >> 6) != 0x2) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    // Overlong forms, surrogates and past U+10FFFF are not UTF-8.
    if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF)) {
      return false;
    }
    i += n;
  }
  return true;
}

double TextRecordReader::Metres(std::size_t i, std::string_view what) const {
  const double value = Double(i, what);
  if (!(std::abs(value) <= kMaxMetres)) {
    Fail(std::string(what) + " must be within 10,000 km (1e7 m) of 0, got " + std::string(Field(i)));
  }
  return value;
}

std::string FormatDouble(double value) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  if (ec != std::errc()) return std::to_string(value);
  return std::string(buf, end);
}

AtomicFileWriter::AtomicFileWriter(const std::filesystem::path& path) : path_(path) {
  // Unique per process and per writer, in the target's folder so that the
  // final rename stays on one file system.
  static std::atomic<unsigned> counter{0};
  temp_path_ = path_;
  temp_path_ += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  // Created here and nowhere else: never through a symlink planted at the
  // name, never over a file that is there already.
  const int fd = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) {
    committed_ = true;  // nothing of ours to remove
    throw InputError::InFile(path_.string(), std::string("cannot open for writing: ") + std::strerror(errno));
  }
  ::close(fd);
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError::InFile(path_.string(), "cannot open for writing");
}

void AtomicFileWriter::Finish() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw InputError::InFile(path_.string(), "write failed (disk full?)");
  finished_ = true;
  std::error_code ec;
  if (std::filesystem::is_directory(std::filesystem::symlink_status(path_, ec))) {
    throw InputError::InFile(path_.string(), "is a folder; a file was to be written there");
  }
}

void AtomicFileSet::Add(const std::filesystem::path& path, std::string_view content) {
  writers_.push_back(std::make_unique<AtomicFileWriter>(path));
  writers_.back()->Stream().write(content.data(), static_cast<std::streamsize>(content.size()));
}

void AtomicFileSet::Commit() {
  // Every file whole before any is renamed; on a throw the writers remove
  // their temporaries.
  for (const auto& w : writers_) w->Finish();
  for (const auto& w : writers_) w->Commit();
  writers_.clear();
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
  }
}

void AtomicFileWriter::Commit() {
  if (out_.is_open()) out_.flush();
  const bool ok = finished_ || static_cast<bool>(out_);
  if (out_.is_open()) out_.close();
  if (!ok || (!finished_ && out_.fail())) {
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
    committed_ = true;
    throw InputError::InFile(path_.string(), "write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(temp_path_, path_, ec);
  committed_ = true;
  if (ec) {
    const std::string reason = ec.message();
    std::filesystem::remove(temp_path_, ec);
    throw InputError::InFile(path_.string(), "cannot replace: " + reason);
  }
}

std::uint64_t FileFingerprint(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::uint64_t h = kFnv1aOffset;
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = Fnv1a64(buf.data(), static_cast<std::size_t>(in.gcount()), h);
  }
  return h;
}

std::uint64_t FolderFingerprint(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::uint64_t h = kFnv1aOffset;
  for (const std::filesystem::path& f : files) {
    const std::string name = f.filename().string();
    h = Fnv1a64(name.data(), name.size() + 1, h);  // with the NUL: "ab"+"c" differs from "a"+"bc"
    const std::uint64_t content = FileFingerprint(f);
    h = Fnv1a64(&content, sizeof content, h);
  }
  return h;
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  AtomicFileWriter writer(path);
  writer.Stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  writer.Commit();
}

std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

}  // namespace proca
