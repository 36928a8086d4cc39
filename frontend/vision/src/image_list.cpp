#include "imgiv/vision/image_list.h"

#include <filesystem>

#include "imgiv/csv/csv_table.h"

namespace imgiv::vision {

std::vector<ImageEntry> readEurocImageList(const std::string& cam_dir) {
  namespace fs = std::filesystem;
  static const csv::TableFormat format{{"timestamp", "filename"}};
  const fs::path data = fs::path(cam_dir) / "data";
  return csv::readTable<ImageEntry>((fs::path(cam_dir) / "data.csv").string(), format, [&](const csv::Row& r) {
    return ImageEntry{r.integer(0), (data / std::string(r.text(1))).string()};
  });
}

}  // namespace imgiv::vision
