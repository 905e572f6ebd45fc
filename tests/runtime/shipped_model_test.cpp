// The shipped model (models/compact.pvn3d) on the shipped held-out scene (models/sample_scene,
// `pvn3d synth` seed 4, a seed none of training, validation or the held-out test set used): every
// ground-truth object must be found, and its ADD-S must stay under kMaxAddsMetres = 4 cm, the
// 95th percentile of ADD-S over the 794 instances of the 200 held-out frames (3.9 cm; median
// 1.2 cm, 90th percentile 2.65 cm; scripts/eval-compact.sh, bench/RESULTS.md). Measured here:
// 1.6, 0.6, 0.4, 2.3 and 2.4 cm. The same bound holds with fp16 features (EstimatorOptions::
// precision; the held-out accuracy of both is in bench/RESULTS.md, "fp16 features").
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "host/eval/bop_dataset.h"
#include "host/eval/evaluator.h"
#include "host/eval/pose_predictor.h"
#include "tests/support/device_test.h"

namespace pvn3d {

std::string precision_label(Precision p) {
  return p == Precision::kFp16 ? "fp16" : "fp32";
}

// gtest prints parameters through PrintTo found next to their type.
void PrintTo(Precision p, std::ostream* os) {
  *os << precision_label(p);
}

}  // namespace pvn3d

namespace pvn3d::test {
namespace {

constexpr double kMaxAddsMetres = 0.04;

std::filesystem::path models_dir() {
  return std::filesystem::path(PVN3D_SOURCE_DIR) / "models";
}

class ShippedModel : public DeviceTest, public ::testing::WithParamInterface<Precision> {};

TEST_P(ShippedModel, PosesEveryObjectOfTheSampleScene) {
  if (GetParam() == Precision::kFp16 && !context().info().supports_fp16_storage())
    GTEST_SKIP() << "the device has no 16-bit storage buffers";
  const auto dataset = bop::Dataset::open((models_dir() / "sample_scene").string(), "test");
  ASSERT_GT(dataset.frame_count(), 0u);
  PredictorOptions po;
  po.kind = "model";
  po.model_path = (models_dir() / "compact.pvn3d").string();
  po.context = shared_context();
  po.precision = GetParam();
  const auto predictor = make_model_predictor(po);
  EvalOptions eo;
  for (const auto& [id, info] : dataset.objects())
    if (info.has_symmetry()) eo.symmetric_obj_ids.insert(id);
  const EvalReport report = evaluate(dataset, *predictor, eo);
  ASSERT_GT(report.instances.size(), 0u);
  std::set<int> classes;
  for (const InstanceResult& r : report.instances) {
    SCOPED_TRACE("frame " + std::to_string(r.im_id) + ", object " + std::to_string(r.obj_id));
    EXPECT_TRUE(r.matched) << "no pose predicted";
    EXPECT_LT(r.adds, kMaxAddsMetres);
    classes.insert(r.obj_id);
  }
  // The scene shows every class of the model, the look-alike pair (clamp 1.0x / 1.3x) included.
  EXPECT_EQ(classes.size(), dataset.objects().size());
}

INSTANTIATE_TEST_SUITE_P(precision, ShippedModel,
                         ::testing::Values(Precision::kFp32, Precision::kFp16),
                         [](const auto& info) { return precision_label(info.param); });

}  // namespace
}  // namespace pvn3d::test
