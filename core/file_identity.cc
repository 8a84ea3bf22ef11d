#include "core/file_identity.h"

#include <sys/stat.h>

#include <algorithm>
#include <optional>
#include <system_error>

#include "core/input_error.h"

namespace proca {
namespace {

namespace fs = std::filesystem;

struct FileId {
  dev_t device;
  ino_t inode;
  bool operator==(const FileId& o) const { return device == o.device && inode == o.inode; }
};

std::optional<FileId> IdOf(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

// Where a write to `p` lands: symlinks at the end followed even when they
// dangle (a write through one creates its target), then made absolute.
fs::path WhereWritten(const fs::path& p) {
  fs::path at = fs::absolute(p);
  std::error_code ec;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(at, ec)); ++hops) {
    const fs::path target = fs::read_symlink(at, ec);
    if (ec) break;
    at = target.is_absolute() ? target : at.parent_path() / target;
  }
  const fs::path resolved = fs::weakly_canonical(at, ec);
  return ec ? at.lexically_normal() : resolved;
}

// The identities of `p` (first, if it exists) and of each existing folder above it.
std::vector<FileId> SelfAndAncestors(const fs::path& p, bool* exists) {
  std::vector<FileId> ids;
  fs::path at = WhereWritten(p);
  *exists = IdOf(at).has_value();
  while (true) {
    if (const auto id = IdOf(at)) ids.push_back(*id);
    if (!at.has_parent_path() || at.parent_path() == at) break;
    at = at.parent_path();
  }
  return ids;
}

std::string Refusal(const NamedPath& out, const NamedPath& in, const std::string& relation) {
  return out.what + " " + out.path.string() + " " + relation + " " + in.what + " " + in.path.string() +
         ", an input of this command; choose another output";
}

}  // namespace

bool SameFile(const fs::path& a, const fs::path& b) {
  const auto ia = IdOf(a);
  const auto ib = IdOf(b);
  return ia && ib && *ia == *ib;
}

void CheckOutputsAreNotInputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  // Each output's identities once, not once per input.
  std::vector<std::vector<FileId>> out_chains(outputs.size());
  std::vector<bool> out_exists(outputs.size(), false);
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    bool exists = false;
    if (!outputs[k].path.empty()) out_chains[k] = SelfAndAncestors(outputs[k].path, &exists);
    out_exists[k] = exists;
  }
  for (const NamedPath& in : inputs) {
    if (in.path.empty()) continue;
    bool in_exists = false;
    const std::vector<FileId> in_chain = SelfAndAncestors(in.path, &in_exists);
    if (!in_exists) continue;
    const FileId in_id = in_chain.front();
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      const NamedPath& out = outputs[k];
      const std::vector<FileId>& out_chain = out_chains[k];
      if (out.path.empty()) continue;
      if (out_exists[k] && out_chain.front() == in_id) throw InputError(Refusal(out, in, "would overwrite"));
      if (std::find(out_chain.begin(), out_chain.end(), in_id) != out_chain.end()) {
        throw InputError(Refusal(out, in, "lies inside"));
      }
      if (out_exists[k] && std::find(in_chain.begin(), in_chain.end(), out_chain.front()) != in_chain.end()) {
        throw InputError(Refusal(out, in, "holds"));
      }
    }
  }
}

void CheckOutputsDiffer(const std::vector<NamedPath>& outputs) {
  std::vector<fs::path> lands;
  for (const NamedPath& o : outputs) {
    std::error_code ec;
    fs::path where = fs::weakly_canonical(fs::absolute(o.path, ec), ec);
    lands.push_back(ec ? fs::absolute(o.path).lexically_normal() : where);
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    for (std::size_t j = i + 1; j < outputs.size(); ++j) {
      if (outputs[i].path.empty() || outputs[j].path.empty()) continue;
      if (lands[i] == lands[j] || SameFile(outputs[i].path, outputs[j].path)) {
        throw InputError(outputs[i].what + " and " + outputs[j].what + " name the same file, " +
                         outputs[i].path.string() + "; give each its own");
      }
    }
  }
}

}  // namespace proca
