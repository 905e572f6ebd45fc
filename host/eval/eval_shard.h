// Evaluating one dataset in N independent processes: `pvn3d eval --shard I/N` evaluates frames
// k with k % N == I and writes every per-frame record (predictions, instance distances, BOP19
// errors, confusion counts) with the options and dataset facts the summary needs; merging the N
// files sorts the records by frame and summarises them with the same code as one process
// (summarize_frames), so the merged tables, JSON and CSV are those of one process exactly
// (doubles are written with enough digits to read back bit for bit).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/eval/evaluator.h"
#include "host/eval/results_writer.h"

namespace pvn3d {

// "I/N" -> (I, N), 0 <= I < N; errors name the text.
std::pair<size_t, size_t> parse_shard(const std::string& text);

struct ShardContext {
  EvalOptions options;
  ReportInfo info;  // csv_path unused
  std::map<int, double> diameters_mm;
  size_t frames_total = 0;  // frames of the whole evaluation, every shard's
};

nlohmann::json shard_json(const EvalReport& report, const ShardContext& context);

struct MergedEvaluation {
  EvalReport report;
  EvalOptions options;
  ReportInfo info;  // csv_path empty
};

// Reads the shard files, checks that they belong to one evaluation (the same options, dataset,
// predictor and N) and cover every frame exactly once, and summarises them.
MergedEvaluation merge_shards(const std::vector<std::string>& paths);

}  // namespace pvn3d
