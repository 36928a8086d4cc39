#include "imgiv/vision/image_list.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "csv_parsing.h"

namespace imgiv::vision {

std::vector<ImageEntry> readEurocImageList(const std::string& cam_dir) {
  namespace fs = std::filesystem;
  const fs::path csv = fs::path(cam_dir) / "data.csv";
  std::ifstream in(csv);
  if (!in) throw std::runtime_error(csv.string() + ": cannot open the image list");
  std::vector<ImageEntry> list;
  std::string line;
  size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view s = detail::trim(line);
    if (s.empty() || s.front() == '#') continue;
    const auto f = detail::splitCommas(s);
    if (f.size() < 2 || f[1].empty())
      detail::csvFail(csv.string(), line_no, "expected 'timestamp,filename'");
    ImageEntry e;
    e.t_ns = detail::parseInt<std::int64_t>(f[0], csv.string(), line_no, "timestamp");
    e.path = (fs::path(cam_dir) / "data" / std::string(f[1])).string();
    list.push_back(std::move(e));
  }
  return list;
}

}  // namespace imgiv::vision
