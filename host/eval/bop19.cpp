#include "host/eval/bop19.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "host/io/file_error.h"
#include "host/io/json_fields.h"

namespace pvn3d::bop19 {

namespace {

constexpr double kPi = 3.14159265358979323846;

// transform.rotation_matrix (C. Gohlke's transformations.py), term by term.
Eigen::Matrix3d rotation_matrix(double angle, const Eigen::Vector3d& axis) {
  const double s = std::sin(angle), c = std::cos(angle);
  Eigen::Vector3d d = axis / std::sqrt(axis.dot(axis));
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * c;
  R += d * d.transpose() * (1.0 - c);
  d *= s;
  Eigen::Matrix3d k;
  k << 0.0, -d.z(), d.y(), d.z(), 0.0, -d.x(), -d.y(), d.x(), 0.0;
  return R + k;
}

// Recall of one error type at one threshold: per image and target object, the estimates in
// order take the unmatched valid instance with the smallest error below the threshold
// (pose_matching.match_poses).
template <typename ErrorOf>
void match(const std::vector<FrameRecord>& frames, double threshold, const ErrorOf& error_of,
           std::map<int, size_t>& matched) {
  for (const FrameRecord& f : frames) {
    for (const Target& t : f.targets) {
      std::vector<int> taken;
      for (const Estimate& e : t.estimates) {
        int best = -1;
        double best_error = threshold;
        for (const GtErrors& g : e.errors) {
          const bool valid =
              std::find(t.valid_gt.begin(), t.valid_gt.end(), g.gt_index) != t.valid_gt.end();
          if (!valid || std::find(taken.begin(), taken.end(), g.gt_index) != taken.end()) continue;
          const double err = error_of(f, t, g);
          if (err < best_error) {
            best = g.gt_index;
            best_error = err;
          }
        }
        if (best >= 0) {
          taken.push_back(best);
          ++matched[t.obj_id];
        }
      }
    }
  }
}

double ratio(size_t a, size_t b) {
  return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
}

}  // namespace

std::vector<double> fraction_thresholds() {
  std::vector<double> out;
  for (int k = 0; 0.05 + k * 0.05 < 0.51; ++k)
    out.push_back(0.05 + k * 0.05);
  return out;
}

std::vector<double> vsd_taus() {
  return fraction_thresholds();
}

std::vector<double> mspd_thresholds() {
  std::vector<double> out;
  for (int v = 5; v < 51; v += 5)
    out.push_back(v);
  return out;
}

std::vector<SymmetryTransform> symmetry_transformations(const bop::ObjectInfo& info, double step) {
  std::vector<SymmetryTransform> disc(1);  // the identity
  for (const Eigen::Matrix4d& T : info.symmetries_discrete)
    disc.push_back({T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>()});
  std::vector<SymmetryTransform> cont;
  for (const bop::ContinuousSymmetry& c : info.symmetries_continuous) {
    const int count = static_cast<int>(std::ceil(kPi / step));
    const double angle = 2.0 * kPi / count;
    for (int i = 0; i < count; ++i) {
      const Eigen::Matrix3d R = rotation_matrix(i * angle, c.axis);
      cont.push_back({R, -R * c.offset_mm + c.offset_mm});
    }
  }
  if (cont.empty()) return disc;
  std::vector<SymmetryTransform> out;
  for (const auto& d : disc)
    for (const auto& c : cont)
      out.push_back({c.R * d.R, c.R * d.t_mm + c.t_mm});
  return out;
}

double mssd(const PoseMm& est, const PoseMm& gt, const std::vector<Eigen::Vector3d>& points,
            const std::vector<SymmetryTransform>& symmetries) {
  std::vector<Eigen::Vector3d> pe(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    pe[i] = est.R * points[i] + est.t;
  double best = std::numeric_limits<double>::infinity();
  for (const SymmetryTransform& s : symmetries) {
    const Eigen::Matrix3d R = gt.R * s.R;
    const Eigen::Vector3d t = gt.R * s.t_mm + gt.t;
    double worst = 0;
    for (size_t i = 0; i < points.size(); ++i)
      worst = std::max(worst, (pe[i] - (R * points[i] + t)).norm());
    best = std::min(best, worst);
  }
  return best;
}

double mspd(const PoseMm& est, const PoseMm& gt, const Eigen::Matrix3d& K,
            const std::vector<Eigen::Vector3d>& points,
            const std::vector<SymmetryTransform>& symmetries) {
  auto project = [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
    // misc.project_pts: P = K [R | t], homogeneous, divided by the third row.
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = K * R;
    P.col(3) = K * t;
    std::vector<Eigen::Vector2d> uv(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d h = P.leftCols<3>() * points[i] + P.col(3);
      uv[i] = h.head<2>() / h.z();
    }
    return uv;
  };
  const auto pe = project(est.R, est.t);
  double best = std::numeric_limits<double>::infinity();
  for (const SymmetryTransform& s : symmetries) {
    const auto pg = project(gt.R * s.R, gt.R * s.t_mm + gt.t);
    double worst = 0;
    for (size_t i = 0; i < points.size(); ++i)
      worst = std::max(worst, (pe[i] - pg[i]).norm());
    best = std::min(best, worst);
  }
  return best;
}

Scores score(const std::vector<FrameRecord>& frames, const std::map<int, double>& diameters_mm) {
  Scores s;
  std::map<int, size_t> targets;
  for (const FrameRecord& f : frames) {
    if (!f.targets.empty()) ++s.images;
    for (const Target& t : f.targets) {
      if (!diameters_mm.count(t.obj_id)) {
        throw std::invalid_argument("bop19::score: no diameter for object " +
                                    std::to_string(t.obj_id));
      }
      targets[t.obj_id] += t.valid_gt.size();
      s.targets += t.valid_gt.size();
    }
  }
  const std::vector<double> fractions = fraction_thresholds(), taus = vsd_taus(),
                            pixels = mspd_thresholds();
  // Per object, the sum over thresholds of matched counts; the pooled recall per threshold.
  std::map<int, double> sum_vsd, sum_mssd, sum_mspd;
  auto run = [&](double threshold, const auto& error_of, std::vector<double>& recalls,
                 std::map<int, double>& per_object) {
    std::map<int, size_t> matched;
    match(frames, threshold, error_of, matched);
    size_t total = 0;
    for (const auto& [obj, n] : targets) {
      total += matched[obj];
      per_object[obj] += ratio(matched[obj], n);
    }
    recalls.push_back(ratio(total, s.targets));
  };
  for (size_t ti = 0; ti < taus.size(); ++ti) {
    for (double theta : fractions) {
      run(
          theta,
          [ti](const FrameRecord&, const Target&, const GtErrors& g) { return g.vsd.at(ti); },
          s.recall_vsd, sum_vsd);
    }
  }
  for (double theta : fractions) {
    run(
        theta,
        [&](const FrameRecord&, const Target& t, const GtErrors& g) {
          return g.mssd / diameters_mm.at(t.obj_id);
        },
        s.recall_mssd, sum_mssd);
  }
  for (double px : pixels) {
    run(
        px,
        [](const FrameRecord& f, const Target&, const GtErrors& g) {
          return static_cast<double>(kMspdReferenceWidth) / f.width * g.mspd;
        },
        s.recall_mspd, sum_mspd);
  }
  auto mean = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  };
  s.ar_vsd = mean(s.recall_vsd);
  s.ar_mssd = mean(s.recall_mssd);
  s.ar_mspd = mean(s.recall_mspd);
  s.ar = (s.ar_vsd + s.ar_mssd + s.ar_mspd) / 3.0;
  for (const auto& [obj, n] : targets) {
    ObjectScores o;
    o.obj_id = obj;
    o.targets = n;
    o.ar_vsd = sum_vsd[obj] / static_cast<double>(s.recall_vsd.size());
    o.ar_mssd = sum_mssd[obj] / static_cast<double>(s.recall_mssd.size());
    o.ar_mspd = sum_mspd[obj] / static_cast<double>(s.recall_mspd.size());
    o.ar = (o.ar_vsd + o.ar_mssd + o.ar_mspd) / 3.0;
    s.objects.push_back(o);
  }
  return s;
}

TargetCounts read_test_targets(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  if (!j.is_array()) throw FileError(path, "expected a list of targets");
  TargetCounts out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string where = path + ": target " + std::to_string(i);
    if (!j[i].is_object()) throw FileError(where, "expected an object");
    auto field = [&](const char* k, long long lo) {
      return static_cast<int>(json_integer(json_field(j[i], k, where), where, k, lo, 1 << 30));
    };
    const int scene = field("scene_id", 0), im = field("im_id", 0), obj = field("obj_id", 0);
    const int count = field("inst_count", 1);
    auto& objs = out[{scene, im}];
    if (objs.count(obj)) {
      throw FileError(where, "scene " + std::to_string(scene) + " image " + std::to_string(im) +
                                 " object " + std::to_string(obj) + " is listed twice");
    }
    objs[obj] = count;
  }
  return out;
}

std::map<int, int> targets_from_gt_info(const bop::Frame& frame) {
  std::map<int, int> out;
  if (frame.gt_info.size() != frame.gt.size()) return out;
  for (size_t g = 0; g < frame.gt.size(); ++g)
    if (frame.gt_info[g].visib_fract >= kMinTargetVisibFract) ++out[frame.gt[g].obj_id];
  return out;
}

}  // namespace pvn3d::bop19
