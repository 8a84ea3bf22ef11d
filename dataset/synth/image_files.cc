#include "dataset/synth/image_files.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/input_error.h"
#include "core/text_io.h"

namespace proca::synth {
namespace {

void WriteEncoded(const std::filesystem::path& path, const cv::Mat& image,
                  const std::vector<int>& params, const std::string& format = "") {
  std::vector<std::uint8_t> bytes;
  const std::string ext = format.empty() ? path.extension().string() : format;
  if (!cv::imencode(ext, image, bytes, params)) {
    throw InputError::InFile(path.string(), "cannot encode image");
  }
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

void WriteEncodedImage(const std::filesystem::path& path, const std::string& format, int width, int height,
                       int channels, const std::uint8_t* pixels, std::size_t row_bytes) {
  const cv::Mat view(height, width, CV_8UC(channels), const_cast<std::uint8_t*>(pixels), row_bytes);
  WriteEncoded(path, view, {}, format);
}

void WriteRgbImage(const std::filesystem::path& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb, int jpeg_quality) {
  const cv::Mat view(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  WriteEncoded(path, bgr, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
}

void WriteGrayImage(const std::filesystem::path& path, int width, int height,
                    const std::vector<std::uint8_t>& gray) {
  const cv::Mat view(height, width, CV_8UC1, const_cast<std::uint8_t*>(gray.data()));
  WriteEncoded(path, view, {cv::IMWRITE_PNG_COMPRESSION, 3});
}

double ReadMaskShare(const std::filesystem::path& path) {
  const cv::Mat mask = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (mask.empty()) throw InputError::InFile(path.string(), "cannot read mask image");
  return static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
}

void WriteContactSheet(const std::filesystem::path& path, const std::vector<Thumbnail>& cells,
                       int columns, int cell_w, int cell_h, const std::string& title) {
  const int label_h = 18, title_h = 26;
  const int rows = (static_cast<int>(cells.size()) + columns - 1) / columns;
  cv::Mat sheet(title_h + rows * (cell_h + label_h), columns * cell_w, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::putText(sheet, title, {6, 19}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {255, 255, 255}, 1, cv::LINE_AA);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Thumbnail& c = cells[i];
    cv::Mat img;
    if (!c.rgb.empty()) {
      cv::cvtColor(cv::Mat(c.height, c.width, CV_8UC3, const_cast<std::uint8_t*>(c.rgb.data())), img,
                   cv::COLOR_RGB2BGR);
    } else {
      img = cv::imread(c.image.string(), cv::IMREAD_COLOR);
      if (img.empty()) throw InputError::InFile(c.image.string(), "cannot read image");
    }
    if (!c.mask.empty()) {
      const cv::Mat mask = cv::imread(c.mask.string(), cv::IMREAD_GRAYSCALE);
      if (!mask.empty() && mask.size() == img.size()) {
        cv::Mat red(img.size(), CV_8UC3, cv::Scalar(0, 0, 255));
        cv::Mat blended;
        cv::addWeighted(img, 0.55, red, 0.45, 0, blended);
        blended.copyTo(img, mask);
      }
    }
    cv::Mat small;
    cv::resize(img, small, {cell_w, cell_h}, 0, 0, cv::INTER_AREA);
    const int x = static_cast<int>(i % columns) * cell_w;
    const int y = title_h + static_cast<int>(i / columns) * (cell_h + label_h);
    small.copyTo(sheet(cv::Rect(x, y, cell_w, cell_h)));
    cv::putText(sheet, c.label, {x + 4, y + cell_h + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                {230, 230, 230}, 1, cv::LINE_AA);
  }
  WriteEncoded(path, sheet, {cv::IMWRITE_PNG_COMPRESSION, 3});
}

}  // namespace proca::synth
