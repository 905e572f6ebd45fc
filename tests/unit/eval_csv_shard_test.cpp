// `pvn3d eval --predictions CSV` (any method's BOP19 results file as the predictor) and
// `--shard I/N` + merge: a CSV written by one evaluation scores the same when read back, bad
// files are refused naming the line, and three shards merged equal one process exactly.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "host/eval/csv_predictor.h"
#include "host/eval/eval_shard.h"
#include "host/eval/evaluator.h"
#include "host/eval/occlusion_report.h"
#include "host/eval/results_writer.h"
#include "host/io/json_fields.h"
#include "tests/support/mini_dataset.h"
#include "tests/support/temp_dir.h"

namespace pvn3d {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Ground truth moved a little per instance, so the errors are not all zero, written as a CSV.
std::string write_perturbed_csv(const bop::Dataset& d, const std::string& path) {
  GtPredictor gt(d);
  EvalReport r = evaluate(d, gt, {});
  int k = 0;
  for (auto& f : r.predictions) {
    f.seconds = 0.25 + 0.01 * k;
    for (auto& p : f.poses) {
      p.t.x() += 0.002 * (k % 7);
      p.t.z() += 0.003 * (k % 5);
      p.score = 0.1 + 0.05 * (k % 11);
      ++k;
    }
  }
  write_bop_csv(path, r);
  return path;
}

class EvalCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    test::make_mini_dataset(dir.path().string());
    dataset = std::make_unique<bop::Dataset>(bop::Dataset::open(dir.path().string(), "test"));
  }
  std::string file(const std::string& name, const std::string& text) {
    std::ofstream(dir.file(name)) << text;
    return dir.file(name);
  }
  std::string refusal(const std::string& text) {
    try {
      CsvPredictor p(file("bad.csv", text), *dataset);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "accepted";
  }
  test::TempDir dir;
  std::unique_ptr<bop::Dataset> dataset;
};

TEST_F(EvalCsv, TheGroundTruthWrittenAndReadBackScoresPerfectly) {
  GtPredictor gt(*dataset);
  const EvalReport direct = evaluate(*dataset, gt, {});
  write_bop_csv(dir.file("gt.csv"), direct);
  CsvPredictor csv(dir.file("gt.csv"), *dataset);
  const EvalReport back = evaluate(*dataset, csv, {});
  ASSERT_EQ(back.instances.size(), direct.instances.size());
  for (size_t i = 0; i < back.instances.size(); ++i) {
    EXPECT_TRUE(back.instances[i].matched);
    EXPECT_LT(back.instances[i].add, 1e-6);  // the CSV's 9 digits
  }
  EXPECT_NEAR(back.all.add_auc, 100.0, 1e-3);
  ASSERT_TRUE(back.has_bop19) << back.bop19_missing;
  EXPECT_EQ(back.bop19.ar, 1.0);
  EXPECT_EQ(csv.name(), "csv:" + dir.file("gt.csv"));
}

TEST_F(EvalCsv, BadFilesAreRefusedNamingTheLine) {
  const std::string R = "1 0 0 0 1 0 0 0 1", t = "0 0 800";
  const std::string head = "scene_id,im_id,obj_id,score,R,t,time\n";
  auto row = [&](const std::string& s) { return head + s + "\n"; };
  EXPECT_NE(refusal(row("0,0,1,0.5," + R + "," + t)).find("line 2: 6 comma-separated fields"),
            std::string::npos);
  EXPECT_NE(refusal(row("0,0,1,high," + R + "," + t + ",1")).find("score 'high'"),
            std::string::npos);
  EXPECT_NE(refusal(row("0,0,1,0.5,1 0 0 0 1 0 0 0," + t + ",1")).find("R has 8 numbers"),
            std::string::npos);
  EXPECT_NE(refusal(row("0,0,1,0.5,2 0 0 0 1 0 0 0 1," + t + ",1")).find("not a rotation"),
            std::string::npos);
  EXPECT_NE(refusal(row("0,0,1,nan," + R + "," + t + ",1")).find("not a finite number"),
            std::string::npos);
  EXPECT_NE(refusal(row("7,0,1,0.5," + R + "," + t + ",1")).find("scene 7 image 0 is not in"),
            std::string::npos);
  EXPECT_NE(refusal(row("0,0,99,0.5," + R + "," + t + ",1")).find("obj_id 99"), std::string::npos);
  EXPECT_NE(refusal(row("0,0,-1,0.5," + R + "," + t + ",1")).find("not a non-negative integer"),
            std::string::npos);
  EXPECT_NE(refusal(head + "0,0,1,0.5," + R + "," + t + ",1\n0,0,2,0.5," + R + "," + t + ",1.5\n")
                .find("line 3: time 1.5 differs"),
            std::string::npos);
  EXPECT_NE(refusal(head).find("no estimates"), std::string::npos);
  EXPECT_NE(refusal("").find("no estimates"), std::string::npos);
  // The toolkit's own writer puts no newline after the last line and may leave out the header.
  EXPECT_EQ(refusal("0,0,1,0.5," + R + "," + t + ",-1"), "accepted");
}

TEST_F(EvalCsv, ThreeShardsMergedAreOneProcessExactly) {
  const std::string csv = write_perturbed_csv(*dataset, dir.file("perturbed.csv"));
  ReportInfo info;
  info.dataset = "mini";
  info.split = "test";
  info.predictor = "csv:" + csv;
  info.csv_path = dir.file("out.csv");
  CsvPredictor one(csv, *dataset);
  EvalOptions o;
  o.symmetric_obj_ids = {2};
  const EvalReport single = evaluate(*dataset, one, o);
  ASSERT_TRUE(single.has_bop19);
  ASSERT_LT(single.bop19.ar, 1.0);  // the perturbation shows
  ASSERT_GT(single.bop19.ar, 0.0);
  const nlohmann::json want = report_json(single, o, info);
  write_bop_csv(dir.file("single.csv"), single);

  std::vector<std::string> shards;
  for (size_t i = 0; i < 3; ++i) {
    EvalOptions so = o;
    so.shard_index = i;
    so.shard_count = 3;
    CsvPredictor p(csv, *dataset);
    const EvalReport part = evaluate(*dataset, p, so);
    EXPECT_LE(part.frames, 1u);  // 3 frames over 3 shards
    ShardContext c{so, info, {}, dataset->frame_count()};
    for (const auto& [id, obj] : dataset->objects())
      c.diameters_mm[id] = obj.diameter_mm;
    shards.push_back(dir.file("shard" + std::to_string(i) + ".json"));
    write_json_file(shards.back(), shard_json(part, c));
  }
  // Any order.
  const MergedEvaluation m = merge_shards({shards[2], shards[0], shards[1]});
  ReportInfo merged_info = m.info;
  merged_info.csv_path = info.csv_path;
  EXPECT_EQ(report_json(m.report, m.options, merged_info), want);
  write_bop_csv(dir.file("merged.csv"), m.report);
  EXPECT_EQ(bytes_of(dir.file("merged.csv")), bytes_of(dir.file("single.csv")));
  EXPECT_EQ(m.report.confusions.size(), single.confusions.size());
  // Each instance's visib_fract travels with its record: the occlusion bins agree too.
  const OcclusionReport single_occlusion = occlusion_report(single.instances, o);
  EXPECT_TRUE(single_occlusion.available);
  EXPECT_EQ(occlusion_json(occlusion_report(m.report.instances, m.options)),
            occlusion_json(single_occlusion));

  // Refusals: a shard missing, given twice, of another evaluation, not a shard at all.
  auto merge_error = [&](const std::vector<std::string>& files) {
    try {
      merge_shards(files);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("merged");
  };
  EXPECT_NE(merge_error({shards[0], shards[1]}).find("shard(s) 2 of 3 missing"), std::string::npos);
  EXPECT_NE(merge_error({shards[0], shards[0], shards[1]}).find("shard 0 of 3 is given twice"),
            std::string::npos);
  nlohmann::json other = read_json_file(shards[1]);
  other["evaluation"]["options"]["min_visib_fract"] = 0.5;
  write_json_file(dir.file("other.json"), other);
  EXPECT_NE(merge_error({shards[0], dir.file("other.json"), shards[2]})
                .find("belongs to another evaluation"),
            std::string::npos);
  EXPECT_NE(merge_error({file("x.json", "{\"a\": 1}")}).find("not a pvn3d eval shard"),
            std::string::npos);
  EXPECT_THROW(parse_shard("3/3"), std::runtime_error);
  EXPECT_THROW(parse_shard("1"), std::runtime_error);
  EXPECT_THROW(parse_shard("-1/3"), std::runtime_error);
  EXPECT_EQ(parse_shard("2/3"), std::make_pair(size_t{2}, size_t{3}));
}

}  // namespace
}  // namespace pvn3d
