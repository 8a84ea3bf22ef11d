#include "learning/translation_check.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/input_error.h"
#include "dataset/synth/image_files.h"
#include "learning/place_encoder.h"

namespace proca {

namespace fs = std::filesystem;

ColourSignature ColourSignatureOf(const RgbImage& image) {
  ColourSignature s{};
  const std::size_t n = static_cast<std::size_t>(image.size) * image.size;
  if (n == 0) return s;
  for (int c = 0; c < 3; ++c) {
    double sum = 0, sq = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = image.rgb[3 * i + c] / 255.0;
      sum += v;
      sq += v * v;
    }
    const double mean = sum / n;
    s[c] = mean;
    s[3 + c] = std::sqrt(std::max(0.0, sq / n - mean * mean));
  }
  return s;
}

WeatherClassifier::WeatherClassifier(const std::vector<std::vector<ColourSignature>>& signatures) {
  ColourSignature sum{}, sq{};
  std::size_t count = 0;
  for (const auto& domain : signatures) {
    if (domain.empty()) throw InputError("weather classifier: an appearance domain has no images");
    ColourSignature centroid{};
    for (const ColourSignature& s : domain) {
      for (int k = 0; k < 6; ++k) {
        centroid[k] += s[k] / domain.size();
        sum[k] += s[k];
        sq[k] += s[k] * s[k];
      }
    }
    count += domain.size();
    centroids_.push_back(centroid);
  }
  for (int k = 0; k < 6; ++k) {
    const double mean = sum[k] / count;
    const double sd = std::sqrt(std::max(0.0, sq[k] / count - mean * mean));
    scale_[k] = sd > 1e-9 ? 1.0 / sd : 0.0;  // a constant dimension cannot tell domains apart
  }
}

int WeatherClassifier::Classify(const ColourSignature& s) const {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d < centroids_.size(); ++d) {
    double dist = 0;
    for (int k = 0; k < 6; ++k) dist += std::pow((s[k] - centroids_[d][k]) * scale_[k], 2);
    if (dist < best_d) best_d = dist, best = static_cast<int>(d);
  }
  return best;
}

std::vector<float> StructureOf(const RgbImage& image) {
  const int n = image.size;
  cv::Mat rgb(n, n, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat gray, gx, gy, mag;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  gray.convertTo(gray, CV_32F);
  cv::Sobel(gray, gx, CV_32F, 1, 0);
  cv::Sobel(gray, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, mag);
  std::vector<float> out(mag.begin<float>(), mag.end<float>());
  double mean = 0;
  for (float v : out) mean += v;
  mean /= std::max<std::size_t>(1, out.size());
  double norm = 0;
  for (float& v : out) {
    v = static_cast<float>(v - mean);
    norm += static_cast<double>(v) * v;
  }
  norm = std::sqrt(norm);
  for (float& v : out) v = norm > 1e-9 ? static_cast<float>(v / norm) : 0.f;
  return out;
}

double StructureCorrelation(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) throw InputError("structure maps of different sizes");
  double dot = 0;
  for (std::size_t i = 0; i < a.size(); ++i) dot += static_cast<double>(a[i]) * b[i];
  return dot;
}

namespace {

// Share of images whose best structural match among `sources` is sources[i].
double SceneKept(const std::vector<RgbImage>& images, const std::vector<std::vector<float>>& sources) {
  int kept = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::vector<float> s = StructureOf(images[i]);
    std::size_t best = 0;
    double best_c = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < sources.size(); ++j) {
      const double c = StructureCorrelation(s, sources[j]);
      if (c > best_c) best_c = c, best = j;
    }
    kept += best == i ? 1 : 0;
  }
  return images.empty() ? 0.0 : static_cast<double>(kept) / images.size();
}

double WeatherHits(const WeatherClassifier& classifier, const std::vector<RgbImage>& images,
                   const std::vector<int>& target) {
  int hits = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    hits += classifier.Classify(ColourSignatureOf(images[i])) == target[i] ? 1 : 0;
  }
  return images.empty() ? 0.0 : static_cast<double>(hits) / images.size();
}

cv::Mat Tile(const RgbImage& im, int size) {
  cv::Mat rgb(im.size, im.size, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data())), bgr, out;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  // Nearest neighbour: enlarged, not smoothed, so the sheet shows what the network made.
  cv::resize(bgr, out, cv::Size(size, size), 0, 0, size >= im.size ? cv::INTER_NEAREST : cv::INTER_AREA);
  return out;
}

void WriteSheet(const fs::path& png, const std::vector<std::vector<const RgbImage*>>& rows) {
  if (rows.empty()) return;
  const int size = std::max(128, rows[0][0]->size);
  cv::Mat sheet(static_cast<int>(rows.size()) * size, static_cast<int>(rows[0].size()) * size, CV_8UC3);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      Tile(*rows[r][c], size).copyTo(sheet(cv::Rect(static_cast<int>(c) * size, static_cast<int>(r) * size, size, size)));
    }
  }
  if (!png.parent_path().empty()) fs::create_directories(png.parent_path());
  synth::WriteEncodedImage(png, ".png", sheet.cols, sheet.rows, sheet.channels(), sheet.data, sheet.step[0]);
}

}  // namespace

TranslationCheck CheckTranslations(const TranslationCheckOptions& options,
                                   const std::function<void(std::size_t, std::size_t)>& progress) {
  return CheckTranslations(*PlaceEncoder::Load(options.model, options.threads), options, progress);
}

TranslationCheck CheckTranslations(const PlaceEncoder& encoder, const TranslationCheckOptions& options,
                                   const std::function<void(std::size_t, std::size_t)>& progress) {
  if (options.pairs < 1) throw InputError("translate: --pairs must be at least 1");
  const ProcaModelSpec& spec = encoder.Spec();
  TrainingSetOptions subset = options.subset;
  subset.drop_emptied_domains = true;
  const TrainingSet set = LoadTrainingSet(options.data, subset);
  if (set.appearances != spec.appearances) {
    const auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (const std::string& a : v) s += (s.empty() ? "" : ",") + a;
      return s;
    };
    throw InputError(options.data.string() + ": its appearance domains (" + list(set.appearances) +
                     ") are not the run's (" + list(spec.appearances) + ")");
  }
  const std::vector<std::vector<RgbImage>> images = ReadTrainingImages(set, spec.profile.crop_size, progress);

  TranslationCheck check;
  check.checkpoint = encoder.Checkpoint();
  check.domains = spec.Appearances();
  std::vector<std::vector<ColourSignature>> signatures(check.domains);
  for (std::size_t d = 0; d < images.size(); ++d) {
    for (const RgbImage& im : images[d]) signatures[set.domains[d].appearance].push_back(ColourSignatureOf(im));
  }
  const WeatherClassifier classifier(signatures);
  int real_hits = 0, real_count = 0;
  for (int a = 0; a < check.domains; ++a) {
    for (const ColourSignature& s : signatures[a]) real_hits += classifier.Classify(s) == a ? 1 : 0;
    real_count += static_cast<int>(signatures[a].size());
  }
  check.weather_of_real = static_cast<double>(real_hits) / real_count;

  // The training's domain-balanced draw (its crops and flips unused: the
  // images are resized to the crop size, as at test time).
  PairSampler sampler(set, spec.profile, options.seed);
  check.pairs = options.pairs;
  std::vector<RgbImage> xs, ys;
  std::vector<int> x_appearance, y_appearance;
  for (int i = 0; i < options.pairs; ++i) {
    const TrainingPair p = sampler.Next();
    xs.push_back(images[p.x.domain][p.x.index]);
    ys.push_back(images[p.y.domain][p.y.index]);
    x_appearance.push_back(set.domains[p.x.domain].appearance);
    y_appearance.push_back(set.domains[p.y.domain].appearance);
  }
  // In batches: the paper profile's generator holds 256 x 54 x 54 maps per image.
  std::vector<RgbImage> translated, reconstructed;
  const std::size_t batch = 16;
  for (std::size_t i = 0; i < xs.size(); i += batch) {
    const std::size_t j = std::min(xs.size(), i + batch);
    const std::vector<RgbImage> x(xs.begin() + i, xs.begin() + j), y(ys.begin() + i, ys.begin() + j);
    const std::vector<int> ay(y_appearance.begin() + i, y_appearance.begin() + j);
    const std::vector<int> ax(x_appearance.begin() + i, x_appearance.begin() + j);
    for (RgbImage& t : encoder.Translate(x, y, ay)) translated.push_back(std::move(t));
    for (RgbImage& t : encoder.Translate(x, x, ax)) reconstructed.push_back(std::move(t));
  }

  std::vector<std::vector<float>> sources;  // x first (so index i is x_i), then every y
  for (const RgbImage& im : xs) sources.push_back(StructureOf(im));
  for (const RgbImage& im : ys) sources.push_back(StructureOf(im));
  check.weather_of_inputs = WeatherHits(classifier, xs, y_appearance);
  check.translated = {WeatherHits(classifier, translated, y_appearance), SceneKept(translated, sources)};
  check.reconstructed = {WeatherHits(classifier, reconstructed, x_appearance), SceneKept(reconstructed, sources)};

  if (!options.sheet.empty()) {
    std::vector<std::vector<const RgbImage*>> rows;
    for (std::size_t i = 0; i < xs.size() && static_cast<int>(i) < options.sheet_rows; ++i) {
      rows.push_back({&xs[i], &ys[i], &translated[i], &reconstructed[i]});
    }
    WriteSheet(options.sheet, rows);
  }
  return check;
}

}  // namespace proca
