#include "dataset/retrieval_pairs_io.h"

#include <set>
#include <utility>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca {

std::map<std::string, std::vector<ListedReference>> ReadRetrievalPairs(const std::filesystem::path& path) {
  TextRecordReader reader(path);
  std::map<std::string, std::vector<ListedReference>> out;
  std::set<std::pair<std::string, std::string>> seen;
  while (reader.Next()) {
    reader.ExpectFields(2, "query_name reference_name");
    const std::string query(reader.Field(0)), reference(reader.Field(1));
    if (!IsValidUtf8(query) || !IsValidUtf8(reference)) reader.Fail("a name is not valid UTF-8");
    if (!seen.emplace(query, reference).second) reader.Fail("the pair " + query + " " + reference + " is listed twice");
    out[query].push_back({reference, reader.LineNumber()});
  }
  return out;
}

std::string RetrievalPairsText(const std::vector<RetrievalPair>& pairs) {
  std::string text;
  for (const RetrievalPair& p : pairs) {
    for (const std::string* name : {&p.query, &p.reference}) {
      if (name->empty() || name->find_first_of(" \t\r\n") != std::string::npos) {
        throw InputError("image name '" + *name + "' is empty or holds whitespace: hloc's pairs cannot hold it");
      }
    }
    text += p.query + ' ' + p.reference + '\n';
  }
  return text;
}

}  // namespace proca
