#include "retrieval/gray_image.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/input_error.h"

namespace proca {

namespace {

// `m` (8-bit grey) shrunk so that its longer side is at most max_side (> 0).
GrayImage Shrunk(cv::Mat m, int max_side) {
  const int side = std::max(m.cols, m.rows);
  if (max_side > 0 && side > max_side) {
    const double s = static_cast<double>(max_side) / side;
    cv::Mat small;
    cv::resize(m, small, cv::Size(std::max(1, static_cast<int>(m.cols * s + 0.5)), std::max(1, static_cast<int>(m.rows * s + 0.5))),
               0, 0, cv::INTER_AREA);
    m = small;
  }
  GrayImage g;
  g.width = m.cols;
  g.height = m.rows;
  g.pixels.resize(static_cast<std::size_t>(m.cols) * m.rows);
  for (int y = 0; y < m.rows; ++y) std::copy_n(m.ptr<std::uint8_t>(y), m.cols, g.pixels.data() + static_cast<std::size_t>(y) * m.cols);
  return g;
}

}  // namespace

GrayImage ReadGrayImage(const std::filesystem::path& path, int max_side) {
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw InputError::InFile(path.string(), "cannot read the image");
  return Shrunk(m, max_side);
}

GrayImage GrayImageOf(const ColorImage& image, int max_side) {
  std::vector<std::uint8_t> gray = GrayPixels(image);
  return Shrunk(cv::Mat(image.height, image.width, CV_8UC1, gray.data()), max_side);
}

}  // namespace proca
