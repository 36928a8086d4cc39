#pragma once
// The EuRoC image list: cam0/data.csv ("#timestamp [ns],filename") beside cam0/data/*.png.
#include <cstdint>
#include <string>
#include <vector>

namespace imgiv::vision {

struct ImageEntry {
  std::int64_t t_ns = 0;
  std::string path;  // absolute or relative to the working directory, ready for cv::imread
};

// cam_dir is the folder holding data.csv and data/. Throws std::runtime_error (file, line)
// when data.csv is missing or malformed; image files are not opened here.
std::vector<ImageEntry> readEurocImageList(const std::string& cam_dir);

}  // namespace imgiv::vision
