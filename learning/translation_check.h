// `proca translate`: does a trained run change the weather of an image while
// keeping its scene? Translations of held-out pairs are scored with measures
// that do not come from the run's own networks (its discriminators would
// grade their own generator):
//
//   weather  a nearest-centroid classifier of the appearance domain on colour
//            statistics (per-channel mean and standard deviation), fitted to
//            the real images of the data; a translation into y's domain
//            counts when the classifier names y's domain.
//   scene    the correlation of gradient-magnitude maps; a translation of x
//            counts when, among every input image of the check (all x and
//            all y), its best match is x.
//
// The same scores of the untranslated inputs and of the self-reconstructions
// are the floor and the ceiling to read them against. No LibTorch here.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "learning/training_data.h"

namespace proca {

// Per-channel mean and standard deviation of an image, in [0, 1].
using ColourSignature = std::array<double, 6>;
ColourSignature ColourSignatureOf(const RgbImage& image);

// Nearest-centroid classifier over colour signatures, each dimension scaled
// by its standard deviation over the fitted images.
class WeatherClassifier {
 public:
  // signatures[d]: the images of appearance domain d (at least one each).
  explicit WeatherClassifier(const std::vector<std::vector<ColourSignature>>& signatures);
  int Classify(const ColourSignature& s) const;
  int Domains() const { return static_cast<int>(centroids_.size()); }

 private:
  std::vector<ColourSignature> centroids_;
  ColourSignature scale_{};
};

// Gradient magnitude of the luminance, zero mean and unit norm (all zero for
// a flat image), so that a dot product is a correlation of structure.
std::vector<float> StructureOf(const RgbImage& image);
double StructureCorrelation(const std::vector<float>& a, const std::vector<float>& b);

struct TranslationCheckOptions {
  std::filesystem::path model;  // run folder or checkpoint
  std::filesystem::path data;   // training layout (label file) or domain folders
  TrainingSetOptions subset;    // the frames to check on (hold them out of training); a
                                // domain with none left is skipped
  int pairs = 64;
  std::uint64_t seed = 1;
  std::filesystem::path sheet;  // PNG of the first sheet_rows pairs (empty: none)
  int sheet_rows = 8;
  int threads = 2;
};

struct TranslationScores {
  double weather = 0;  // share classified as the target domain
  double scene = 0;    // share whose best structural match is its own source
};

struct TranslationCheck {
  std::filesystem::path checkpoint;
  int pairs = 0, domains = 0;
  double weather_of_real = 0;    // the classifier on the data's own images (its ceiling)
  double weather_of_inputs = 0;  // x untranslated, scored against y's domain (the floor)
  TranslationScores translated;     // x in y's appearance, against y's domain
  TranslationScores reconstructed;  // x in its own appearance, against x's domain
};

class PlaceEncoder;

// Throws InputError for a missing run or data, or the "all" variant.
TranslationCheck CheckTranslations(const TranslationCheckOptions& options,
                                   const std::function<void(std::size_t, std::size_t)>& progress = {});
// The same with the run already loaded (options.model and threads unused).
TranslationCheck CheckTranslations(const PlaceEncoder& encoder, const TranslationCheckOptions& options,
                                   const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace proca
