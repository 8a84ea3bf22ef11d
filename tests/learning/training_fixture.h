// Small training sets written on the fly for the PROCA tests: a PROCA
// layout (label file, train<X> and train<X>O folders) and a plain
// folder-per-domain layout. Each image is a smooth pattern tinted by its
// domain, with a dark block standing in for an occluder.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace proca::testing {

inline void WritePatternImage(const std::filesystem::path& path, int variant, int domain, bool occluded) {
  std::filesystem::create_directories(path.parent_path());
  cv::Mat img(48, 64, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const int v = (x * (3 + variant) + y * (5 + 2 * variant)) % 256;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>((v + 60 * domain) % 256),
                                          static_cast<uchar>((255 - v) / (1 + domain)),
                                          static_cast<uchar>((v / 2 + 40 * variant) % 256));
    }
  }
  if (occluded) cv::rectangle(img, cv::Rect(8 + 4 * variant, 16, 20, 24), cv::Scalar(20, 20, 20), cv::FILLED);
  cv::imwrite(path.string(), img);
}

// dir/labels.json + dir/CMU_urban/train{A,B,C}[O]/img<i>.png
inline void WriteProcaLayout(const std::filesystem::path& dir, int per_domain = 3) {
  std::string json = "{";
  const char* appearances[] = {"A", "B", "C"};
  for (int a = 0; a < 3; ++a) {
    for (bool occ : {false, true}) {
      const std::string folder = std::string("CMU_urban/train") + appearances[a] + (occ ? "O" : "");
      json += std::string(json.size() > 1 ? "," : "") + "\"" + folder + "\": [";
      for (int i = 0; i < per_domain; ++i) {
        const std::string name = "img" + std::to_string(i) + ".png";
        WritePatternImage(dir / folder / name, i, a, occ);
        json += std::string(i ? "," : "") + "\"" + name + "\"";
      }
      json += "]";
    }
  }
  json += "}";
  std::ofstream(dir / "labels.json") << json;
}

// dir/summer/frame<i>.png, dir/winter/frame<i>.png
inline void WriteDomainFolders(const std::filesystem::path& dir, int per_domain = 4) {
  const char* domains[] = {"summer", "winter"};
  for (int d = 0; d < 2; ++d) {
    for (int i = 0; i < per_domain; ++i) {
      WritePatternImage(dir / domains[d] / ("frame" + std::to_string(i) + ".png"), i, d, false);
    }
  }
}

}  // namespace proca::testing
