// hloc's retrieval pairs: one `query_name reference_name` per line, a
// query's references best first, as hloc's pairs_from_retrieval writes them
// and its match_features and localize_sfm read them (docs/formats.md).
// Reading them makes any retrieval (NetVLAD, OpenIBL) a candidate source of
// `proca localize --retrieval pairs`; writing them feeds proca's retrieval
// to hloc's matchers.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace proca {

struct RetrievalPair {
  std::string query, reference;
};

struct ListedReference {
  std::string name;
  std::size_t line = 0;  // in the file, for error messages
};

// Each query's references in the file's order. Throws InputError
// "FILE:LINE: ..." for a line that is not two names, a name that is not
// UTF-8 or a pair listed twice.
std::map<std::string, std::vector<ListedReference>> ReadRetrievalPairs(const std::filesystem::path& path);

// The file's text, one pair per line in the given order. Throws
// InputError for a name that is empty or holds whitespace.
std::string RetrievalPairsText(const std::vector<RetrievalPair>& pairs);

}  // namespace proca
