// The retrieval index past the demo's size: N clustered 256-float
// descriptors (1,000 centres plus noise, as in place_index_bench) in one
// index type per run, so that each process's memory is its own. Prints one
// JSON object: build seconds, the resident memory the index holds (RSS after
// building minus RSS with the descriptors alone), the process's peak,
// bytes per entry, median search milliseconds over 200 queries and
// recall@10 against the exact scan.
//
//   proca_index_scale N TYPE              TYPE: flat, flat16, hnsw, ivfpq (PlaceIndex)
//   proca_index_scale N ondisk-build DIR  IVF-PQ with FAISS's OnDiskInvertedLists in DIR
//   proca_index_scale N ondisk-search DIR the same index, its lists memory-mapped
//
// The on-disk pair is how an index larger than RAM is served: the coarse
// quantiser and codebooks in memory, the inverted lists paged in from the
// file as queries touch them. The build step writes the queries and their
// exact neighbours beside the index, so the search step never holds the
// descriptors.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <faiss/IndexFlat.h>
#include <faiss/IndexIVFPQ.h>
#include <faiss/index_io.h>
#include <faiss/invlists/OnDiskInvertedLists.h>

#include "retrieval/place_index.h"

namespace {

namespace fs = std::filesystem;
constexpr int kDim = 256, kQueries = 200, kTop = 10;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A field of /proc/self/status in MB (VmRSS: now, VmHWM: peak).
double StatusMb(const char* field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field, 0) == 0) return std::stod(line.substr(std::strlen(field) + 1)) / 1024.0;
  }
  return 0;
}

struct Data {
  std::vector<float> base;      // N x kDim
  std::vector<float> queries;   // kQueries x kDim
  std::vector<std::vector<std::size_t>> truth;
  std::vector<int> centre, query_centre;  // each entry's and query's cluster: its "place"
};

int NearCentre(std::mt19937& rng, const std::vector<float>& centres, float* out) {
  std::uniform_int_distribution<std::size_t> pick(0, centres.size() / kDim - 1);
  std::normal_distribution<float> g(0, 0.5f / std::sqrt(static_cast<float>(kDim)));
  const std::size_t k = pick(rng);
  const float* c = &centres[k * kDim];
  double n = 0;
  for (int j = 0; j < kDim; ++j) {
    out[j] = c[j] + g(rng);
    n += static_cast<double>(out[j]) * out[j];
  }
  for (int j = 0; j < kDim; ++j) out[j] = static_cast<float>(out[j] / std::sqrt(n));
  return static_cast<int>(k);
}

Data MakeData(std::size_t n) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0, 1);
  std::vector<float> centres(1000 * kDim);
  for (float& x : centres) x = g(rng);
  Data d;
  d.base.resize(n * kDim);
  for (std::size_t i = 0; i < n; ++i) d.centre.push_back(NearCentre(rng, centres, &d.base[i * kDim]));
  d.queries.resize(kQueries * kDim);
  for (int q = 0; q < kQueries; ++q) {
    d.query_centre.push_back(NearCentre(rng, centres, &d.queries[static_cast<std::size_t>(q) * kDim]));
  }
  // The exact top 10 by a plain scan (no second copy of the descriptors).
  for (int q = 0; q < kQueries; ++q) {
    const float* x = &d.queries[static_cast<std::size_t>(q) * kDim];
    std::vector<std::pair<float, std::size_t>> best;
    for (std::size_t i = 0; i < n; ++i) {
      const float* y = &d.base[i * kDim];
      float s = 0;
      for (int j = 0; j < kDim; ++j) s += x[j] * y[j];
      if (best.size() < kTop) {
        best.emplace_back(s, i);
        std::push_heap(best.begin(), best.end(), std::greater<>());
      } else if (s > best.front().first) {
        std::pop_heap(best.begin(), best.end(), std::greater<>());
        best.back() = {s, i};
        std::push_heap(best.begin(), best.end(), std::greater<>());
      }
    }
    std::vector<std::size_t> ids;
    for (const auto& b : best) ids.push_back(b.second);
    d.truth.push_back(ids);
  }
  return d;
}

// recall10: the share of the exact top 10 found; same_place1: the share
// of queries whose first result is of the query's own cluster (what a
// place index is for: with 1,000 entries per cluster at 1M, the exact top
// 10 within a cluster are near-ties that any compressed code reorders).
template <typename Search>
void Report(const std::string& type, std::size_t n, const char* seconds_label, double build_s, double index_mb,
            double bytes_per_entry, const std::vector<float>& queries, const std::vector<std::vector<std::size_t>>& truth,
            const std::vector<int>& centre, const std::vector<int>& query_centre, Search search) {
  std::vector<double> ms;
  double found = 0, same_place = 0;
  for (int q = 0; q < kQueries; ++q) {
    const auto t = std::chrono::steady_clock::now();
    const std::vector<std::size_t> ids = search(&queries[static_cast<std::size_t>(q) * kDim]);
    ms.push_back(1000 * Seconds(t));
    const std::set<std::size_t> want(truth[static_cast<std::size_t>(q)].begin(), truth[static_cast<std::size_t>(q)].end());
    for (std::size_t id : ids) found += want.count(id);
    same_place += !ids.empty() && centre[ids.front()] == query_centre[static_cast<std::size_t>(q)];
  }
  std::nth_element(ms.begin(), ms.begin() + kQueries / 2, ms.end());
  std::printf(
      "{\"type\": \"%s\", \"entries\": %zu, \"dimension\": %d, \"%s\": %.1f, \"index_mb\": %.0f, "
      "\"bytes_per_entry\": %.1f, \"peak_rss_mb\": %.0f, \"rss_after_search_mb\": %.0f, \"search_ms_median\": %.3f, "
      "\"recall10\": %.3f, \"same_place1\": %.3f}\n",
      type.c_str(), n, kDim, seconds_label, build_s, index_mb, bytes_per_entry, StatusMb("VmHWM:"), StatusMb("VmRSS:"),
      ms[kQueries / 2], found / (kQueries * kTop), same_place / kQueries);
}

int RunPlaceIndex(std::size_t n, const std::string& type) {
  const Data d = MakeData(n);
  const double before = StatusMb("VmRSS:");
  proca::PlaceIndexOptions o;
  o.type = proca::IndexTypeNamed(type);
  proca::PlaceIndex index(kDim, o);
  const auto t = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < n; ++i) index.Add("r" + std::to_string(i), i % 2 ? "c1" : "c0", &d.base[i * kDim]);
  index.Finish();
  const double build_s = Seconds(t);
  Report(type, n, "build_s", build_s, StatusMb("VmRSS:") - before, index.BytesPerReference(), d.queries, d.truth,
         d.centre, d.query_centre, [&](const float* q) {
           std::vector<std::size_t> ids;
           for (const proca::RetrievalHit& h : index.Search(q, kTop)) ids.push_back(h.reference);
           return ids;
         });
  return 0;
}

// IVF-PQ as PlaceIndex builds it (4 sqrt(N) lists, 64-byte codes, 16
// probes) but trained on a sample, its lists then moved into an
// OnDiskInvertedLists file.
int BuildOnDisk(std::size_t n, const fs::path& dir) {
  fs::create_directories(dir);
  const Data d = MakeData(n);
  const auto t = std::chrono::steady_clock::now();
  const int lists = static_cast<int>(std::lround(4 * std::sqrt(static_cast<double>(n))));
  auto* quantizer = new faiss::IndexFlatIP(kDim);
  faiss::IndexIVFPQ ivf(quantizer, kDim, static_cast<std::size_t>(lists), 64, 8, faiss::METRIC_INNER_PRODUCT);
  ivf.own_fields = true;
  // Trained on a sample, as one would for an index larger than RAM: 50
  // points per list (FAISS asks for at least 39), the rest only encoded.
  const std::size_t sample = std::min(n, static_cast<std::size_t>(lists) * 50);
  ivf.train(static_cast<faiss::Index::idx_t>(sample), d.base.data());
  ivf.add(static_cast<faiss::Index::idx_t>(n), d.base.data());
  auto* on_disk = new faiss::OnDiskInvertedLists(ivf.nlist, ivf.code_size, (dir / "lists.ivfdata").c_str());
  on_disk->merge_from_1(ivf.invlists);
  ivf.replace_invlists(on_disk, true);
  faiss::write_index(&ivf, (dir / "index.faiss").c_str());
  std::ofstream out(dir / "queries.bin", std::ios::binary);
  out.write(reinterpret_cast<const char*>(d.queries.data()), static_cast<std::streamsize>(d.queries.size() * 4));
  for (const auto& ids : d.truth) {
    out.write(reinterpret_cast<const char*>(ids.data()), static_cast<std::streamsize>(ids.size() * sizeof(std::size_t)));
  }
  out.write(reinterpret_cast<const char*>(d.query_centre.data()), static_cast<std::streamsize>(kQueries * sizeof(int)));
  out.write(reinterpret_cast<const char*>(d.centre.data()), static_cast<std::streamsize>(n * sizeof(int)));
  std::printf("{\"type\": \"ondisk-build\", \"entries\": %zu, \"trained_on\": %zu, \"build_s\": %.1f, "
              "\"lists_file_mb\": %.0f, \"peak_rss_mb\": %.0f}\n",
              n, sample, Seconds(t), static_cast<double>(fs::file_size(dir / "lists.ivfdata")) / 1048576.0, StatusMb("VmHWM:"));
  return 0;
}

int SearchOnDisk(std::size_t n, const fs::path& dir) {
  std::vector<float> queries(kQueries * kDim);
  std::vector<std::vector<std::size_t>> truth(kQueries, std::vector<std::size_t>(kTop));
  std::ifstream in(dir / "queries.bin", std::ios::binary);
  in.read(reinterpret_cast<char*>(queries.data()), static_cast<std::streamsize>(queries.size() * 4));
  for (auto& ids : truth) in.read(reinterpret_cast<char*>(ids.data()), static_cast<std::streamsize>(kTop * sizeof(std::size_t)));
  std::vector<int> query_centre(kQueries), centre(n);
  in.read(reinterpret_cast<char*>(query_centre.data()), static_cast<std::streamsize>(kQueries * sizeof(int)));
  in.read(reinterpret_cast<char*>(centre.data()), static_cast<std::streamsize>(n * sizeof(int)));
  if (!in) {
    std::fprintf(stderr, "%s: run ondisk-build first\n", (dir / "queries.bin").c_str());
    return 1;
  }
  const double before = StatusMb("VmRSS:");
  const auto t = std::chrono::steady_clock::now();
  std::unique_ptr<faiss::Index> index(faiss::read_index((dir / "index.faiss").c_str()));
  auto* ivf = dynamic_cast<faiss::IndexIVF*>(index.get());
  ivf->nprobe = 16;
  // FAISS's prefetch starts 32 threads per search: 3.9 ms a query here
  // against 0.14 ms without (20,000 entries); the lists are paged in as
  // they are touched instead. (The file is mapped by the on-disk lists'
  // own reader: IO_FLAG_MMAP is for in-memory lists and breaks these.)
  if (auto* lists = dynamic_cast<faiss::OnDiskInvertedLists*>(ivf->invlists)) lists->prefetch_nthread = 0;
  const double load_s = Seconds(t);
  const double loaded_mb = StatusMb("VmRSS:") - before;
  Report("ondisk-search", n, "load_s", load_s, loaded_mb, 1048576.0 * loaded_mb / static_cast<double>(n), queries, truth,
         centre, query_centre, [&](const float* q) {
           std::vector<float> scores(kTop);
           std::vector<faiss::Index::idx_t> labels(kTop);
           index->search(1, q, kTop, scores.data(), labels.data());
           std::vector<std::size_t> ids;
           for (faiss::Index::idx_t l : labels) {
             if (l >= 0) ids.push_back(static_cast<std::size_t>(l));
           }
           return ids;
         });
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s N flat|flat16|hnsw|ivfpq | N ondisk-build DIR | N ondisk-search DIR\n", argv[0]);
    return 2;
  }
  const std::size_t n = std::stoull(argv[1]);
  const std::string type = argv[2];
  if (type == "ondisk-build" || type == "ondisk-search") {
    if (argc < 4) {
      std::fprintf(stderr, "%s needs a folder\n", type.c_str());
      return 2;
    }
    return type == "ondisk-build" ? BuildOnDisk(n, argv[3]) : SearchOnDisk(n, argv[3]);
  }
  return RunPlaceIndex(n, type);
}
