#include "solver/scan/pictures.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "solver/model/model_dot.h"

namespace hv::scan {

void WriteVolumeSlices(const carve::Volume& v, const std::string& path, int slices) {
  const int n = std::max(1, std::min(slices, v.nz()));
  const int cols = std::min(n, 4), rows = (n + cols - 1) / cols;
  const int label_h = 22;
  cv::Mat img(rows * (v.ny() + label_h), cols * v.nx(), CV_8UC3, cv::Scalar(40, 40, 40));
  for (int t = 0; t < n; ++t) {
    const int k = n == 1 ? 0 : t * (v.nz() - 1) / (n - 1);
    const int x0 = (t % cols) * v.nx(), y0 = (t / cols) * (v.ny() + label_h);
    for (int j = 0; j < v.ny(); ++j) {
      for (int i = 0; i < v.nx(); ++i) {
        cv::Vec3b c;
        switch (v.at(i, j, k)) {
          case carve::Label::kUnknown:
            c = {90, 90, 90};
            break;
          case carve::Label::kFree:
            c = {255, 255, 255};
            break;
          case carve::Label::kBody:
            c = {40, 130, 230};
            break;  // orange (BGR)
          case carve::Label::kConvexEdge:
            c = {40, 40, 220};
            break;  // red
          case carve::Label::kConcaveEdge:
            c = {220, 90, 40};
            break;  // blue
        }
        // Image up = world +x (the table's front), right = world -y, as the cameras see it.
        img.at<cv::Vec3b>(y0 + label_h + (v.nx() - 1 - i) * v.ny() / v.nx(),
                          x0 + (v.ny() - 1 - j) * v.nx() / v.ny()) = c;
      }
    }
    char text[64];
    std::snprintf(text, sizeof text, "z = %.1f mm", 1e3 * v.Centre(0, 0, k).z());
    cv::putText(img, text, {x0 + 6, y0 + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": cannot write image");
}

std::vector<std::string> WriteGraphPictures(const model::Model& m, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::string dot = (std::filesystem::path(dir) / "graph.dot").string();
  {
    std::ofstream out(dot);
    out << model::ModelToDot(m);
    if (!out) throw std::runtime_error(dot + ": cannot write");
  }
  std::vector<std::string> written{dot};
  for (const char* fmt : {"svg", "png"}) {
    const std::string target =
        (std::filesystem::path(dir) / (std::string("graph.") + fmt)).string();
    const std::string cmd =
        std::string("dot -T") + fmt + " '" + dot + "' -o '" + target + "' 2>/dev/null";
    if (std::system(cmd.c_str()) == 0) written.push_back(target);
  }
  return written;
}

}  // namespace hv::scan
