#include "localization/sift_features.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/input_error.h"

namespace proca {
namespace {

ImageFeatures Extract(const cv::Mat& gray, const SiftOptions& options) {
  ImageFeatures f;
  f.width = gray.cols;
  f.height = gray.rows;
  cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(options.max_features, 3, options.contrast_threshold, options.edge_threshold, 1.6);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(gray, cv::noArray(), keypoints, descriptors);
  // nfeatures keeps the strongest, but ties at the cut can leave a few more.
  const std::size_t n = std::min<std::size_t>(keypoints.size(), static_cast<std::size_t>(options.max_features));
  f.keypoints.reserve(n);
  f.descriptors.resize(n * kDescriptorSize);
  for (std::size_t i = 0; i < n; ++i) {
    // OpenCV puts the top-left pixel centre at (0, 0), COLMAP at (0.5, 0.5):
    // +0.5. But OpenCV's SIFT finds keypoints on a 2x upsampled image and
    // halves their coordinates, which ignores that upsampled pixel i sits at
    // i/2 - 0.25: its keypoints are 0.25 px too far right and down (measured
    // on a blob, sift_features_test). Hence +0.25 in all.
    f.keypoints.emplace_back(keypoints[i].pt.x + 0.25f, keypoints[i].pt.y + 0.25f);
    SiftToRootSiftBytes(descriptors.ptr<float>(static_cast<int>(i)), f.descriptors.data() + i * kDescriptorSize);
  }
  return f;
}

}  // namespace

void SiftToRootSiftBytes(const float* sift, std::uint8_t* out) {
  double l1 = 0;
  for (int k = 0; k < kDescriptorSize; ++k) l1 += std::abs(sift[k]);
  for (int k = 0; k < kDescriptorSize; ++k) {
    const double v = l1 > 0 ? std::sqrt(std::abs(sift[k]) / l1) : 0.0;
    out[k] = static_cast<std::uint8_t>(std::min(255.0, std::round(512.0 * v)));
  }
}

ImageFeatures ExtractSiftFeatures(const std::filesystem::path& image, const SiftOptions& options) {
  const cv::Mat gray = cv::imread(image.string(), cv::IMREAD_GRAYSCALE);
  if (gray.empty()) throw InputError::InFile(image.string(), "cannot read the image");
  return Extract(gray, options);
}

ImageFeatures ExtractSiftFeatures(const std::uint8_t* gray, int width, int height, const SiftOptions& options) {
  if (gray == nullptr || width <= 0 || height <= 0) throw InputError("SIFT: empty image");
  const cv::Mat view(height, width, CV_8UC1, const_cast<std::uint8_t*>(gray));
  return Extract(view, options);
}

}  // namespace proca
