#include "host/eval/csv_predictor.h"
#include "host/io/file_error.h"

#include <Eigen/LU>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace pvn3d {

namespace {

constexpr const char* kHeader = "scene_id,im_id,obj_id,score,R,t,time";
constexpr double kTimeTolerance = 0.001;  // seconds, check_consistent_timings
constexpr double kRotationTolerance = 1e-2;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::stringstream ss(s);
  while (std::getline(ss, cur, sep))
    out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

double parse_double(const std::string& text, const std::string& where, const char* what) {
  const std::string t = trim(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw FileError(where, std::string(what) + " '" + t + "' is not a finite number");
  }
  return v;
}

int parse_id(const std::string& text, const std::string& where, const char* what) {
  const double v = parse_double(text, where, what);
  if (v < 0 || v > (1 << 30) || v != std::floor(v)) {
    throw FileError(where,
                    std::string(what) + " '" + trim(text) + "' is not a non-negative integer");
  }
  return static_cast<int>(v);
}

std::vector<double> parse_numbers(const std::string& text, size_t n, const std::string& where,
                                  const char* what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string tok;
  while (ss >> tok)
    out.push_back(parse_double(tok, where, what));
  if (out.size() != n) {
    throw FileError(where, std::string(what) + " has " + std::to_string(out.size()) +
                               " numbers, expected " + std::to_string(n));
  }
  return out;
}

}  // namespace

std::map<std::pair<int, int>, CsvImage> read_bop_results(const std::string& path,
                                                         const bop::Dataset* dataset) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open");
  std::set<std::pair<int, int>> frames;
  if (dataset)
    for (const auto& s : dataset->scenes())
      for (const auto& f : s.frames)
        frames.insert({f.scene_id, f.im_id});
  std::map<std::pair<int, int>, CsvImage> out;
  std::string line;
  size_t line_no = 0, rows = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + " line " + std::to_string(line_no);
    if (line_no == 1 && line.find(kHeader) != std::string::npos) continue;
    if (trim(line).empty()) continue;  // the toolkit's writer ends without a newline; allow one
    const auto f = split(line, ',');
    if (f.size() != 7) {
      throw FileError(where, std::to_string(f.size()) + " comma-separated fields, expected 7 (" +
                                 kHeader + ")");
    }
    const int scene = parse_id(f[0], where, "scene_id"), im = parse_id(f[1], where, "im_id");
    PosePrediction p;
    p.obj_id = parse_id(f[2], where, "obj_id");
    p.score = parse_double(f[3], where, "score");
    const auto R = parse_numbers(f[4], 9, where, "R");
    const auto t = parse_numbers(f[5], 3, where, "t");
    const double time = parse_double(f[6], where, "time");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        p.R(r, c) = R[3 * r + c];
      p.t[r] = t[r] / 1000.0;  // BOP millimetres -> metres
    }
    const double ortho = (p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).norm();
    if (!(ortho <= kRotationTolerance) || p.R.determinant() < 0) {
      throw Error(where + ": R is not a rotation matrix (|R^T R - I| = " + std::to_string(ortho) +
                  ")");
    }
    if (dataset) {
      if (!frames.count({scene, im})) {
        throw FileError(where, "scene " + std::to_string(scene) + " image " + std::to_string(im) +
                                   " is not in " + dataset->root() + "/" + dataset->split());
      }
      if (!dataset->objects().count(p.obj_id)) {
        throw FileError(where, "obj_id " + std::to_string(p.obj_id) +
                                   " is not in the dataset's models_info.json");
      }
    }
    CsvImage& img = out[{scene, im}];
    if (img.poses.empty()) {
      img.seconds = time;
    } else if (time >= 0 && img.seconds >= 0 && std::abs(time - img.seconds) > kTimeTolerance) {
      throw FileError(where, "time " + trim(f[6]) + " differs from the " +
                                 std::to_string(img.seconds) + " s of scene " +
                                 std::to_string(scene) + " image " + std::to_string(im) +
                                 "'s earlier lines (one time per image)");
    }
    img.poses.push_back(p);
    ++rows;
  }
  if (rows == 0) throw FileError(path, "no estimates");
  return out;
}

CsvPredictor::CsvPredictor(const std::string& path, const bop::Dataset& dataset)
    : name_("csv:" + path), images_(read_bop_results(path, &dataset)) {}

std::vector<PosePrediction> CsvPredictor::predict(const FrameInput& frame) {
  const auto it = images_.find({frame.scene_id, frame.im_id});
  return it == images_.end() ? std::vector<PosePrediction>{} : it->second.poses;
}

std::optional<double> CsvPredictor::frame_seconds(int scene_id, int im_id) const {
  const auto it = images_.find({scene_id, im_id});
  return it == images_.end() ? -1.0 : it->second.seconds;
}

std::unique_ptr<PosePredictor> make_csv_predictor(const std::string& csv_path,
                                                  const bop::Dataset& dataset) {
  return std::make_unique<CsvPredictor>(csv_path, dataset);
}

}  // namespace pvn3d
