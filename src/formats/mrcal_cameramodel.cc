// SPDX-License-Identifier: Apache-2.0
// mrcal's .cameramodel files (camera_file.h): a Python dict literal, as mrcal's cameramodel.write
// makes it and reads it back (ast.literal_eval):
//   {
//       'lensmodel':  'LENSMODEL_OPENCV8',
//       'intrinsics': [ fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6,],
//       'extrinsics': [ rx, ry, rz, tx, ty, tz,],      # rt_fromref: camera_from_reference
//       'imagersize': [ width, height,],
//       'valid_intrinsics_region': [ [x, y], ...],      # optional
//       'optimization_inputs': b'...',                  # optional, mrcal's own: skipped
//   }
// The models both tools have: LENSMODEL_PINHOLE (fx fy cx cy) and LENSMODEL_OPENCV4, 5 and 8 (OpenCV's
// coefficients in OpenCV's order, as camera.h has them). Pixels are OpenCV's in both (integer
// coordinates at pixel centres, origin at the top-left pixel's centre).
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/camera_file.h"
#include "formats/camera_file_internal.h"

namespace p4pcal {
namespace internal {

namespace {

constexpr int kMaxDepth = 64;  // mrcal's files nest 3 deep (valid_intrinsics_region)

// The index of the first character at or after `i` that is neither white space nor in a # comment.
size_t SkipSpaceAndComments(const std::string& text, size_t i) {
  while (i < text.size()) {
    if (std::isspace(static_cast<unsigned char>(text[i]))) {
      ++i;
    } else if (text[i] == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else {
      break;
    }
  }
  return i;
}

// A Python literal as ast.literal_eval reads one: what a camera model holds.
struct Literal {
  enum class Kind { kDict, kList, kString, kNumber, kOther } kind = Kind::kOther;
  std::string text;  // kString: the characters
  double number = 0;
  std::vector<std::pair<std::string, Literal>> entries;  // kDict (string keys)
  std::vector<Literal> items;                            // kList: lists and tuples

  const Literal* Find(const std::string& key) const {
    for (const auto& [k, v] : entries) {
      if (k == key) return &v;
    }
    return nullptr;
  }
};

class LiteralParser {
 public:
  LiteralParser(const std::string& text, std::string source) : text_(text), source_(std::move(source)) {}

  StatusOr<Literal> Document() {
    Literal value;
    if (Status s = Value(0, &value); !s.ok()) return s;
    Skip();
    if (at_ < text_.size()) return Error("unexpected text after the model's closing brace");
    return value;
  }

 private:
  Status Error(const std::string& what) const {
    int line = 1;
    for (size_t i = 0; i < at_ && i < text_.size(); ++i) line += text_[i] == '\n';
    return Status::Error(source_ + ": line " + std::to_string(line) + ": " + what);
  }

  void Skip() { at_ = SkipSpaceAndComments(text_, at_); }

  Status Value(int depth, Literal* out) {
    if (depth > kMaxDepth) return Error("nested more than " + std::to_string(kMaxDepth) + " levels deep: not an mrcal model");
    Skip();
    if (at_ >= text_.size()) return Error("the file ends inside the model");
    const char c = text_[at_];
    if (c == '{') return Collection(depth, '}', out);
    if (c == '[' || c == '(') return Collection(depth, c == '[' ? ']' : ')', out);
    if (c == '\'' || c == '"' || ((c == 'b' || c == 'r') && at_ + 1 < text_.size() && (text_[at_ + 1] == '\'' || text_[at_ + 1] == '"'))) {
      return String(out);
    }
    return Scalar(out);
  }

  // A dict ('}') or a list or tuple (']', ')'), trailing comma allowed.
  Status Collection(int depth, char close, Literal* out) {
    ++at_;
    out->kind = close == '}' ? Literal::Kind::kDict : Literal::Kind::kList;
    while (true) {
      Skip();
      if (at_ < text_.size() && text_[at_] == close) {
        ++at_;
        return Status::Ok();
      }
      Literal item;
      if (Status s = Value(depth + 1, &item); !s.ok()) return s;
      if (close == '}') {
        if (item.kind != Literal::Kind::kString) return Error("a key of the model must be a string");
        Skip();
        if (at_ >= text_.size() || text_[at_] != ':') return Error("expected ':' after '" + item.text + "'");
        ++at_;
        Literal value;
        if (Status s = Value(depth + 1, &value); !s.ok()) return s;
        out->entries.emplace_back(item.text, std::move(value));
      } else {
        out->items.push_back(std::move(item));
      }
      Skip();
      if (at_ < text_.size() && text_[at_] == ',') {
        ++at_;
      } else if (!(at_ < text_.size() && text_[at_] == close)) {
        return Error(std::string("expected ',' or '") + close + "'");
      }
    }
  }

  // A quoted string (a b'' bytes literal, as mrcal writes optimization_inputs, is read alike).
  Status String(Literal* out) {
    if (text_[at_] == 'b' || text_[at_] == 'r') ++at_;
    const char quote = text_[at_++];
    out->kind = Literal::Kind::kString;
    while (at_ < text_.size() && text_[at_] != quote) {
      if (text_[at_] == '\n') return Error("a string runs past the end of its line");
      if (text_[at_] == '\\' && at_ + 1 < text_.size()) ++at_;
      out->text += text_[at_++];
    }
    if (at_ >= text_.size()) return Error("a string is not closed");
    ++at_;
    return Status::Ok();
  }

  // A number, True, False or None.
  Status Scalar(Literal* out) {
    const size_t start = at_;
    while (at_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[at_])) || text_[at_] == '.' ||
                                  text_[at_] == '+' || text_[at_] == '-' || text_[at_] == '_')) {
      ++at_;
    }
    const std::string word = text_.substr(start, at_ - start);
    if (word.empty()) return Error(std::string("unexpected '") + text_[at_] + "'");
    if (word == "True" || word == "False" || word == "None") return Status::Ok();
    char* end = nullptr;
    out->number = std::strtod(word.c_str(), &end);
    if (end != word.c_str() + word.size() || !std::isfinite(out->number)) return Error("'" + word + "' is not a number");
    out->kind = Literal::Kind::kNumber;
    return Status::Ok();
  }

  const std::string& text_;
  std::string source_;
  size_t at_ = 0;
};

// The numbers of a list under `key`, exactly `count` of them (0: any).
Status Numbers(const Literal& model, const std::string& key, size_t count, const std::string& source,
               std::vector<double>* out) {
  const Literal* v = model.Find(key);
  if (v == nullptr) return Error(source, key, "missing");
  if (v->kind != Literal::Kind::kList) return Error(source, key, "must be a list of numbers");
  out->clear();
  for (const Literal& item : v->items) {
    if (item.kind != Literal::Kind::kNumber) return Error(source, key, "must be a list of numbers");
    out->push_back(item.number);
  }
  if (count > 0 && out->size() != count) {
    return Error(source, key, "expected " + std::to_string(count) + " numbers, got " + std::to_string(out->size()));
  }
  return Status::Ok();
}

// mrcal's name of a lens model -> the number of its OpenCV coefficients (-1: none p4pcal has).
int OpenCvCoefficientsOf(const std::string& lensmodel) {
  if (lensmodel == "LENSMODEL_PINHOLE") return 0;
  if (lensmodel == "LENSMODEL_OPENCV4") return 4;
  if (lensmodel == "LENSMODEL_OPENCV5") return 5;
  if (lensmodel == "LENSMODEL_OPENCV8") return 8;
  return -1;
}

}  // namespace

bool IsMrcalCameramodel(const std::string& text) {
  const size_t i = SkipSpaceAndComments(text, 0);
  return i < text.size() && text[i] == '{' &&
         (text.find("'lensmodel'", i) != std::string::npos || text.find("\"lensmodel\"", i) != std::string::npos);
}

StatusOr<CameraFile> ParseMrcalCameramodel(const std::string& text, const std::string& source) {
  StatusOr<Literal> document = LiteralParser(text, source).Document();
  if (!document.ok()) return document.status();
  if (document->kind != Literal::Kind::kDict) return Status::Error(source + ": not an mrcal model (expected a dict)");
  const Literal* lensmodel = document->Find("lensmodel");
  if (lensmodel == nullptr || lensmodel->kind != Literal::Kind::kString) return Error(source, "lensmodel", "missing");
  const StatusOr<SplinedModel> splined = SplinedModel::Parse(lensmodel->text);
  const bool is_splined = lensmodel->text.rfind("LENSMODEL_SPLINED_STEREOGRAPHIC_", 0) == 0;
  if (is_splined && !splined.ok()) return Error(source, "lensmodel", splined.status().message());
  const int n = is_splined ? splined->NumParameters() - 4 : OpenCvCoefficientsOf(lensmodel->text);
  if (n < 0) {
    return Error(source, "lensmodel",
                 lensmodel->text + " is not a model p4pcal has (it reads LENSMODEL_PINHOLE, LENSMODEL_OPENCV4, "
                                   "LENSMODEL_OPENCV5, LENSMODEL_OPENCV8 and LENSMODEL_SPLINED_STEREOGRAPHIC_...)");
  }
  CameraFile file;
  std::vector<double> p, size, rt;
  if (Status s = Numbers(*document, "intrinsics", 4 + n, source, &p); !s.ok()) return s;
  if (Status s = Numbers(*document, "imagersize", 2, source, &size); !s.ok()) return s;
  for (double side : size) {
    if (!(side >= 1 && side <= 1 << 20 && side == std::floor(side))) return Error(source, "imagersize", "must be two positive integers");
  }
  Intrinsics& c = file.camera;
  c.fx_px = p[0], c.fy_px = p[1], c.cx_px = p[2], c.cy_px = p[3];
  if (is_splined) {
    c.lens = LensModel::kSplined;
    c.spline = std::make_shared<const SplineSurface>(SplineSurface{*splined, std::vector<double>(p.begin() + 4, p.end())});
  } else if (Status s = FromCoefficients(std::vector<double>(p.begin() + 4, p.end()), source, "intrinsics", &c.distortion);
             !s.ok()) {
    return s;
  }
  c.width_px = static_cast<int>(size[0]);
  c.height_px = static_cast<int>(size[1]);
  if (document->Find("extrinsics") != nullptr) {
    if (Status s = Numbers(*document, "extrinsics", 6, source, &rt); !s.ok()) return s;
    if (rt != std::vector<double>(6, 0.0)) {
      file.camera_from_reference = Pose{RotationFromRvec(Eigen::Vector3d(rt[0], rt[1], rt[2])),
                                        Eigen::Vector3d(rt[3], rt[4], rt[5])};
    }
  }
  if (Status s = c.Validate(); !s.ok()) return Status::Error(source + ": " + s.message());
  return file;
}

}  // namespace internal

StatusOr<std::string> MrcalCameramodelText(const Intrinsics& camera, const Pose* camera_from_reference) {
  if (camera.lens != LensModel::kBrownConrady && camera.lens != LensModel::kSplined) {
    return Status::Error(std::string("mrcal has no ") + LensModelName(camera.lens) +
                         " model (its fisheye models are splined or CAHVORE): write the OpenCV YAML instead");
  }
  if (Status s = camera.Validate(); !s.ok()) return s;
  const Distortion& d = camera.distortion;
  const std::vector<double> eight = {d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6};
  // The leanest of mrcal's models that holds the coefficients: each projects as camera.h does.
  const int n = d.IsRational() ? 8 : d.k3 != 0 ? 5 : d.IsZero() ? 0 : 4;
  std::vector<double> intrinsics = {camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px};
  std::string lensmodel = n == 0 ? "LENSMODEL_PINHOLE" : "LENSMODEL_OPENCV" + std::to_string(n);
  if (camera.lens == LensModel::kSplined) {
    lensmodel = camera.spline->model.Name();
    intrinsics.insert(intrinsics.end(), camera.spline->knots.begin(), camera.spline->knots.end());
  } else {
    intrinsics.insert(intrinsics.end(), eight.begin(), eight.begin() + n);
  }
  std::vector<double> rt(6, 0.0);
  if (camera_from_reference != nullptr) {
    const Eigen::Vector3d r = RvecFromRotation(camera_from_reference->rotation);
    rt = {r(0), r(1), r(2), camera_from_reference->translation_mm(0), camera_from_reference->translation_mm(1),
          camera_from_reference->translation_mm(2)};
  }
  auto list = [](const std::vector<double>& v) {
    std::string s = "[";
    for (double x : v) s += " " + FormatNumber(x, 17) + ",";
    return s + "]";
  };
  std::ostringstream out;
  out << "# written by p4pcal\n{\n    'lensmodel':  '" << lensmodel
      << "',\n\n    # intrinsics are fx,fy,cx,cy,distortion0,distortion1,....\n    'intrinsics': " << list(intrinsics)
      << ",\n\n    # extrinsics are rt_fromref\n    'extrinsics': " << list(rt) << ",\n\n    'imagersize': [ "
      << camera.width_px << ", " << camera.height_px << ",],\n}\n";
  return out.str();
}

}  // namespace p4pcal
