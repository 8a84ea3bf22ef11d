// Line-oriented text files as the benchmark formats use them: one record per
// line, fields separated by whitespace, '#' starting a comment line. Errors
// carry the file name and line number; writes are atomic (temp + rename).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace proca {

// Bound on every length proca reads, in metres: 10,000 km, past any map.
inline constexpr double kMaxMetres = 1e7;

class TextRecordReader {
 public:
  // Throws InputError if the file cannot be opened.
  explicit TextRecordReader(const std::filesystem::path& path);

  // Advances to the next record, skipping blank and comment lines.
  bool Next();
  // Advances to the next physical line, blank or not (for formats such as
  // COLMAP's images.txt where a line's position carries meaning).
  bool NextLine();

  std::size_t NumFields() const { return fields_.size(); }
  std::string_view Field(std::size_t i) const { return fields_.at(i); }
  std::size_t LineNumber() const { return line_number_; }
  const std::string& Path() const { return path_; }

  // Throws InputError "PATH:LINE: message".
  [[noreturn]] void Fail(const std::string& message) const;
  // Fails unless the record has exactly n fields; `format` describes a line.
  void ExpectFields(std::size_t n, std::string_view format) const;
  void ExpectAtLeastFields(std::size_t n, std::string_view format) const;

  // Field i as a finite double / an integer; `what` names it in errors.
  double Double(std::size_t i, std::string_view what) const;
  // Field i as a length in metres (a coordinate, a height, an offset):
  // finite and within kMaxMetres of zero, so that nothing downstream (a k-d
  // tree, an ENU conversion) meets a number it cannot handle.
  double Metres(std::size_t i, std::string_view what) const;
  std::int64_t Int(std::size_t i, std::string_view what) const;

 private:
  std::string path_;
  std::ifstream in_;
  std::string line_;
  std::vector<std::string_view> fields_;
  std::size_t line_number_ = 0;
};

// Whether `text` is well-formed UTF-8: names go into JSON logs and
// reports, which hold nothing else.
bool IsValidUtf8(std::string_view text);

// Shortest decimal text that reads back as exactly the same double.
std::string FormatDouble(double value);

// Writes `path` so that readers see either the old file or the complete new
// one: the content goes to a temporary file in the same folder, which is
// renamed over `path` by Commit(). Without Commit() the temporary is removed.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::filesystem::path& path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::ostream& Stream() { return out_; }
  // Throws InputError if writing failed or `path` is a folder; the file is
  // then still to be renamed into place (AtomicFileSet's first pass).
  void Finish();
  // Throws InputError if writing or renaming failed.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::ofstream out_;
  bool committed_ = false;
  bool finished_ = false;
};

// Several files written as one output (a submission, its log, its table):
// each goes to a temporary, and Commit() renames them into place only once
// every one is whole, so a failure (a full disk, a folder where a file
// goes) leaves none of them new and no temporary behind.
class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;

  // Throws InputError if the temporary cannot be created.
  void Add(const std::filesystem::path& path, std::string_view content);
  // Throws InputError naming the first file that could not be written or
  // put in place; every temporary is then removed.
  void Commit();

 private:
  std::vector<std::unique_ptr<AtomicFileWriter>> writers_;
};

// FNV-1a, 64 bit, continuing from `hash`: enough to catch corruption and to
// fingerprint content, not meant against tampering.
inline constexpr std::uint64_t kFnv1aOffset = 1469598103934665603ull;
inline std::uint64_t Fnv1a64(const void* data, std::size_t n, std::uint64_t hash = kFnv1aOffset) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    hash ^= p[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

// Fnv1a64 of a file's bytes (0-length or unreadable: the offset basis), and
// of a folder's regular files (names and bytes, in name order, not
// recursive): what was read to produce a result, so that a run resumed on
// other inputs is caught.
std::uint64_t FileFingerprint(const std::filesystem::path& file);
std::uint64_t FolderFingerprint(const std::filesystem::path& dir);

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);
// A file's whole content; empty if it does not exist or cannot be read.
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace proca
