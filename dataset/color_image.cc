#include "dataset/color_image.h"

#include <algorithm>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/input_error.h"

namespace proca {

ColorImage ReadColorImage(const std::filesystem::path& path) {
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError::InFile(path.string(), "cannot read the image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ColorImage out;
  out.width = rgb.cols;
  out.height = rgb.rows;
  out.rgb.resize(static_cast<std::size_t>(rgb.cols) * rgb.rows * 3);
  for (int y = 0; y < rgb.rows; ++y) {
    std::copy_n(rgb.ptr<std::uint8_t>(y), static_cast<std::size_t>(rgb.cols) * 3,
                out.rgb.data() + static_cast<std::size_t>(y) * rgb.cols * 3);
  }
  return out;
}

std::vector<std::uint8_t> GrayPixels(const ColorImage& image) {
  CheckColorImage(image, "image");
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(image.width) * image.height);
  cv::Mat gray(image.height, image.width, CV_8UC1, out.data());
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  return out;
}

void CheckColorImage(const ColorImage& image, const std::string& what) {
  if (image.width <= 0 || image.height <= 0) {
    throw InputError(what + ": the image is empty (" + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + ")");
  }
  const std::size_t want = static_cast<std::size_t>(image.width) * image.height * 3;
  if (image.rgb.size() != want) {
    throw InputError(what + ": a " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                     " RGB image has " + std::to_string(want) + " bytes, not " + std::to_string(image.rgb.size()));
  }
}

}  // namespace proca
