// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/corners_file.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>

#include "p4pcal/base/io.h"

namespace p4pcal {
namespace {

bool ParseNumber(const std::string& text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(*value);
}

// The end of an image's block: a block of dashes only is no detection; a detection must have
// every corner of the target. `where` is "file:line: ".
Status CloseImage(int points_per_image, const std::string& where, CornersFileImage* last) {
  if (!last->detected) {
    last->view.pixels_px.clear();
    last->view.relative_sigma.clear();
  }
  const int n = static_cast<int>(last->view.pixels_px.size());
  if (last->detected && n != points_per_image) {
    return Status::Error(where + "image " + last->filename + " has " + std::to_string(n) + " corners, the target has " +
                         std::to_string(points_per_image));
  }
  return Status::Ok();
}

// One row's corner (x, y, level; '-' for a corner not detected or ignored) into the image's view:
// relative sigma 2^level, 0 when ignored.
Status AddCorner(const std::vector<std::string>& f, bool dashes, const std::string& where, CornersFileImage* image) {
  const bool ignored = dashes || (f.size() == 4 && f[3] == "-");
  double x = std::numeric_limits<double>::quiet_NaN(), y = x, level = 0;
  if (!(ignored && f[1] == "-" && f[2] == "-")) {
    if (!ParseNumber(f[1], &x) || !ParseNumber(f[2], &y)) {
      return Status::Error(where + "x and y must be finite numbers (or '-'), got '" + f[1] + "' '" + f[2] + "'");
    }
  }
  if (f.size() == 4 && !ignored && (!ParseNumber(f[3], &level) || level < 0 || level > 30)) {
    return Status::Error(where + "level must be a number in 0..30 or '-', got '" + f[3] + "'");
  }
  image->view.pixels_px.emplace_back(x, y);
  image->view.relative_sigma.push_back(ignored ? 0.0 : std::pow(2.0, level));
  return Status::Ok();
}

}  // namespace

StatusOr<std::vector<CornersFileImage>> ParseCornersFile(const std::string& text, const std::string& source,
                                                         int points_per_image) {
  if (points_per_image < 1) return Status::Error(source + ": the target has no points");
  std::vector<CornersFileImage> images;
  std::set<std::string> finished;
  auto where = [&](int line) { return source + ":" + std::to_string(line) + ": "; };
  auto close = [&](int line) -> Status {
    if (images.empty()) return Status::Ok();
    finished.insert(images.back().filename);
    return CloseImage(points_per_image, where(line), &images.back());
  };
  std::istringstream in(text);
  std::string line;
  int number = 0, last_line = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (f.size() != 3 && f.size() != 4) {
      return Status::Error(where(number) + "expected 'filename x y level', got " + std::to_string(f.size()) + " fields");
    }
    // A row of dashes starting an image's block is "no detection" when the block has no other
    // row, else its first point, ignored.
    const bool dashes = f[1] == "-" && f[2] == "-" && (f.size() == 3 || f[3] == "-");
    const bool same = !images.empty() && images.back().filename == f[0];
    if (!same) {
      if (Status s = close(number); !s.ok()) return s;
      if (finished.count(f[0])) return Status::Error(where(number) + "image " + f[0] + " appears in two separate blocks");
      CornersFileImage image;
      image.filename = f[0];
      image.view.name = f[0];
      image.detected = !dashes;
      images.push_back(std::move(image));
    } else {
      images.back().detected = true;
    }
    CornersFileImage& image = images.back();
    if (static_cast<int>(image.view.pixels_px.size()) >= points_per_image) {
      return Status::Error(where(number) + "image " + f[0] + " has more than " + std::to_string(points_per_image) +
                           " corners (the target's count)");
    }
    if (Status s = AddCorner(f, dashes, where(number), &image); !s.ok()) return s;
    last_line = number;
  }
  if (Status s = close(last_line + 1); !s.ok()) return s;
  if (images.empty()) return Status::Error(source + ": no corners (expected lines 'filename x y level')");
  return images;
}

StatusOr<std::vector<CornersFileImage>> LoadCornersFile(const std::string& path, int points_per_image) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseCornersFile(*text, path, points_per_image);
}

Detection DetectionFromCorners(const CornersFileImage& image) {
  Detection d;
  d.method = DetectionMethod::kCornersFile;
  if (!image.detected) {
    d.status = DetectionStatus::kNotFound;
    d.message = "no detection in the corners file";
    return d;
  }
  for (size_t i = 0; i < image.view.pixels_px.size(); ++i) {
    const double s = image.view.relative_sigma.empty() ? 1.0 : image.view.relative_sigma[i];
    if (!(s > 0) || !image.view.pixels_px[i].allFinite()) continue;
    d.ids.push_back(static_cast<int>(i));
    d.pixels.push_back(image.view.pixels_px[i]);
  }
  d.status = DetectionStatus::kOk;
  d.message = std::to_string(d.ids.size()) + " points from the corners file";
  return d;
}

std::string CornersFileText(const std::vector<CornersFileImage>& images) {
  std::ostringstream out;
  out << "# filename x y level\n";
  for (const CornersFileImage& image : images) {
    if (!image.detected) {
      out << image.filename << " - - -\n";
      continue;
    }
    for (size_t i = 0; i < image.view.pixels_px.size(); ++i) {
      const double s = image.view.relative_sigma.empty() ? 1.0 : image.view.relative_sigma[i];
      const Eigen::Vector2d& p = image.view.pixels_px[i];
      if (!(s > 0) || !p.allFinite()) {
        out << image.filename << " - - -\n";  // an ignored point
        continue;
      }
      out << image.filename << ' ' << FormatNumber(p(0)) << ' ' << FormatNumber(p(1)) << ' '
          << FormatNumber(std::log2(s), 12) << "\n";
    }
  }
  return out.str();
}

}  // namespace p4pcal
