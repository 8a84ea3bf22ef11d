// SeqSLAM's single-frame matcher: a small thumbnail whose patches are each
// normalised to zero mean and unit variance, which removes most of the
// illumination change between traversals.
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/json_fields.h"
#include "core/text_io.h"
#include "retrieval/descriptor_methods.h"

namespace proca {
namespace {

class TinyDescriptor : public GlobalDescriptor {
 public:
  explicit TinyDescriptor(const DescriptorOptions& options) : options_(options) {}
  std::string Method() const override { return "tiny"; }
  int Dimension() const override { return options_.tiny.width * options_.tiny.height; }

  std::vector<float> Encode(const GrayImage& image) const override {
    const cv::Mat src(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
    cv::Mat small;
    cv::resize(src, small, cv::Size(options_.tiny.width, options_.tiny.height), 0, 0, cv::INTER_AREA);
    std::vector<float> d(static_cast<std::size_t>(Dimension()));
    const int p = options_.tiny.patch;
    for (int py = 0; py < options_.tiny.height; py += p) {
      for (int px = 0; px < options_.tiny.width; px += p) {
        const int ey = std::min(py + p, options_.tiny.height), ex = std::min(px + p, options_.tiny.width);
        double sum = 0, sum2 = 0;
        int n = 0;
        for (int y = py; y < ey; ++y) {
          for (int x = px; x < ex; ++x) {
            const double v = small.at<std::uint8_t>(y, x);
            sum += v;
            sum2 += v * v;
            ++n;
          }
        }
        const double mean = sum / n;
        // A flat patch stays zero instead of amplifying noise.
        const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
        for (int y = py; y < ey; ++y) {
          for (int x = px; x < ex; ++x) {
            d[static_cast<std::size_t>(y * options_.tiny.width + x)] =
                sd > 1.0 ? static_cast<float>((small.at<std::uint8_t>(y, x) - mean) / sd) : 0.f;
          }
        }
      }
    }
    double norm = 0;
    for (float v : d) norm += static_cast<double>(v) * v;
    norm = std::sqrt(norm);
    if (norm > 0) {
      for (float& v : d) v = static_cast<float>(v / norm);
    }
    return d;
  }

  std::vector<float> Encode(const std::filesystem::path& image) const override { return Encode(ReadGrayImage(image)); }
  std::vector<float> Encode(const ColorImage& image, std::vector<float>* shift_columns) const override {
    if (shift_columns) shift_columns->clear();
    return Encode(GrayImageOf(image));
  }

  void Save(const std::filesystem::path& dir) const override {
    std::filesystem::create_directories(dir);
    const nlohmann::json j = {{"method", "tiny"},
                              {"tiny_width", options_.tiny.width},
                              {"tiny_height", options_.tiny.height},
                              {"tiny_patch", options_.tiny.patch}};
    WriteFileAtomically(dir / "descriptor.json", j.dump(2) + "\n");
  }

 private:
  DescriptorOptions options_;
};

void CheckTiny(const DescriptorOptions& options, const OptionChecker& checker) {
  checker.Within("--tiny-width", options.tiny.width, 1, 4096);
  checker.Within("--tiny-height", options.tiny.height, 1, 4096);
  checker.Within("--tiny-patch", options.tiny.patch, 1, std::max(options.tiny.width, options.tiny.height));
}

// Nothing to learn: the references are just encoded.
std::unique_ptr<GlobalDescriptor> TrainTiny(const DescriptorOptions& options,
                                            const std::vector<std::filesystem::path>& refs,
                                            std::vector<std::vector<float>>* out, const EncodeProgress& progress) {
  auto d = std::make_unique<TinyDescriptor>(options);
  out->assign(refs.size(), {});
  ParallelEncode(
      refs.size(), options.threads, [&](std::size_t i) { (*out)[i] = d->Encode(refs[i]); }, progress);
  return d;
}

std::unique_ptr<GlobalDescriptor> LoadTiny(const std::filesystem::path& dir, const nlohmann::json& j) {
  DescriptorOptions options;
  options.method = "tiny";
  options.tiny.width = JsonInt(j.at("tiny_width"));
  options.tiny.height = JsonInt(j.at("tiny_height"));
  options.tiny.patch = JsonInt(j.at("tiny_patch"));
  CheckDescriptorOptions(options, (dir / "descriptor.json").string());
  return std::make_unique<TinyDescriptor>(options);
}

}  // namespace

const DescriptorMethod kTinyMethod = {"tiny", CheckTiny, TrainTiny, LoadTiny};

}  // namespace proca
