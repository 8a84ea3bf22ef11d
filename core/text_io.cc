#include "core/text_io.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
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
  out_.open(temp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError::InFile(path_.string(), "cannot open for writing");
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);
  }
}

void AtomicFileWriter::Commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) {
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
