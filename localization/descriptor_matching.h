// Nearest-neighbour matching of RootSIFT bytes (L2), with Lowe's ratio test
// and a mutual (cross) check, as hloc's NN-ratio matcher does for SIFT.
#pragma once

#include <cstdint>
#include <vector>

namespace proca {

struct MatchOptions {
  double ratio = 0.8;   // best distance < ratio * second best; 1 disables
  bool mutual = true;   // the query keypoint is also the reference keypoint's nearest
  // Reject matches farther than this (RootSIFT bytes have L2 norm ~512).
  double max_distance = 400;
};

struct DescriptorMatch {
  int query = 0;
  int reference = 0;
  float distance = 0;  // L2, in descriptor bytes
};

// `query` is nq x 128 bytes, `reference` nr x 128. One matrix product of
// all pairs: matching costs O(nq * nr * 128).
std::vector<DescriptorMatch> MatchDescriptors(const std::uint8_t* query, std::size_t nq,
                                              const std::uint8_t* reference, std::size_t nr,
                                              const MatchOptions& options = {});

}  // namespace proca
