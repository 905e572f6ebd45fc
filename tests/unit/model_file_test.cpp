// The model file reader: a round trip, and every kind of damage refused with a message that
// names the tensor or field.
#include "host/model_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>

#include "host/safetensors.h"

namespace pvn3d {
namespace {

const Model& tiny_model() {
  static const Model m = make_random_model(NetworkConfig::tiny(), 5);
  return m;
}

// The pieces of a valid file, to damage one at a time and write again.
struct Parts {
  std::map<std::string, std::string> metadata;
  std::vector<std::string> names;
  std::vector<std::vector<int64_t>> shapes;
  std::vector<std::vector<float>> data;

  static Parts of(const Model& m) {
    const std::vector<std::byte> bytes = serialize_model(m);
    const SafetensorsFile f = parse_safetensors(bytes, "valid");
    Parts p;
    p.metadata = f.metadata;
    for (const auto& t : f.tensors) {
      p.names.push_back(t.name);
      p.shapes.push_back(t.shape);
      p.data.push_back(t.to_f32());
    }
    return p;
  }
  std::vector<std::byte> write() const {
    std::vector<SafetensorsOutput> out;
    for (size_t i = 0; i < names.size(); ++i)
      out.push_back({names[i], SafetensorsDType::kF32, shapes[i],
                     std::as_bytes(std::span<const float>(data[i]))});
    return write_safetensors(metadata, out);
  }
  size_t index(const std::string& name) const {
    return std::find(names.begin(), names.end(), name) - names.begin();
  }
};

std::string error_of(const std::vector<std::byte>& bytes) {
  try {
    parse_model(bytes, "model.pvn3d");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "(accepted)";
}

void expect_error(const std::vector<std::byte>& bytes, const std::string& fragment) {
  const std::string m = error_of(bytes);
  EXPECT_NE(m.find(fragment), std::string::npos) << "message: " << m;
  EXPECT_NE(m.find("model.pvn3d"), std::string::npos) << "the file is not named: " << m;
}

TEST(ModelFile, RoundTripKeepsEverything) {
  const Model& m = tiny_model();
  const Model back = parse_model(serialize_model(m), "mem");
  EXPECT_EQ(back.config.to_json(), m.config.to_json());
  EXPECT_EQ(back.classes, m.classes);
  ASSERT_EQ(back.objects.size(), m.objects.size());
  EXPECT_EQ(back.objects[1].keypoints, m.objects[1].keypoints);
  EXPECT_EQ(back.objects[2].corners, m.objects[2].corners);
  EXPECT_EQ(back.source, m.source);
  ASSERT_EQ(back.weights.tensors().size(), m.weights.tensors().size());
  for (const auto& [key, t] : m.weights.tensors()) {
    const WeightTensor& b = back.weights.get(key, t.shape);
    ASSERT_EQ(0, std::memcmp(b.data.data(), t.data.data(), t.data.size() * 4)) << key;
  }
  EXPECT_EQ(back.parameter_count(), m.parameter_count());
}

TEST(ModelFile, RefusesBrokenContainers) {
  std::vector<std::byte> good = serialize_model(tiny_model());
  expect_error(std::vector<std::byte>(good.begin(), good.begin() + 5), "not a safetensors file");
  expect_error(std::vector<std::byte>(good.begin(), good.begin() + good.size() / 2), "truncated");

  std::vector<std::byte> huge = good;
  const uint64_t len = uint64_t{1} << 40;
  std::memcpy(huge.data(), &len, 8);
  expect_error(huge, "absurd");

  std::vector<std::byte> junk = good;
  junk[8] = std::byte{'#'};
  expect_error(junk, "not valid JSON");

  // The last tensor loses its final bytes: its offsets now leave the file.
  std::vector<std::byte> cut(good.begin(), good.end() - 4);
  expect_error(cut, "outside the");
}

TEST(ModelFile, RefusesBadTensorEntries) {
  Parts p = Parts::of(tiny_model());
  auto header_edit = [&](const std::function<void(nlohmann::json&)>& edit) {
    std::vector<std::byte> bytes = p.write();
    uint64_t len;
    std::memcpy(&len, bytes.data(), 8);
    nlohmann::json h = nlohmann::json::parse(reinterpret_cast<const char*>(bytes.data() + 8),
                                             reinterpret_cast<const char*>(bytes.data() + 8 + len));
    edit(h);
    std::string text = h.dump();
    while (text.size() < len)
      text += ' ';
    EXPECT_EQ(text.size(), len) << "the edit grew the header; keep edits the same size or smaller";
    std::memcpy(bytes.data() + 8, text.data(), len);
    return bytes;
  };
  const std::string key = "cnn.model.feats.conv1.weight";
  expect_error(header_edit([&](auto& h) { h[key]["dtype"] = "F16"; }), "dtype F16");
  expect_error(header_edit([&](auto& h) { h[key]["shape"][0] = 4; }), "but its shape needs");
  expect_error(header_edit([&](auto& h) { h[key]["shape"][1] = -3; }),
               "not a non-negative integer");
  expect_error(header_edit([&](auto& h) {
                 auto off = h[key]["data_offsets"];
                 h["cnn.model.feats.bn1.weight"]["data_offsets"] = off;
                 h["cnn.model.feats.bn1.weight"]["shape"] = h[key]["shape"];
               }),
               "overlap");
}

TEST(ModelFile, RefusesWeightsThatDoNotFitTheConfiguration) {
  const std::string key = "SEG_layer.3.conv.weight";
  {
    Parts p = Parts::of(tiny_model());
    const size_t i = p.index(key);
    p.names.erase(p.names.begin() + i);
    p.shapes.erase(p.shapes.begin() + i);
    p.data.erase(p.data.begin() + i);
    expect_error(p.write(), "missing " + key);
  }
  {
    Parts p = Parts::of(tiny_model());
    const size_t i = p.index(key);
    p.shapes[i] = {p.shapes[i][0] + 1, p.shapes[i][1], 1};
    p.data[i].resize(p.data[i].size() + p.shapes[i][1]);
    expect_error(p.write(), "shape of " + key);
  }
  {
    Parts p = Parts::of(tiny_model());
    p.names.push_back("cnn.model.feats.fc.weight");
    p.shapes.push_back({2, 2});
    p.data.push_back({1, 2, 3, 4});
    expect_error(p.write(), "unexpected cnn.model.feats.fc.weight");
  }
  {
    Parts p = Parts::of(tiny_model());
    p.data[p.index(key)][3] = NAN;
    expect_error(p.write(), key + " holds a NaN");
  }
  {
    Parts p = Parts::of(tiny_model());
    p.data[p.index("cnn.model.feats.bn1.running_var")][0] = INFINITY;
    expect_error(p.write(), "cnn.model.feats.bn1.running_var holds a NaN or infinite value");
  }
}

TEST(ModelFile, RefusesBadMetadata) {
  auto with = [](const std::string& field, const std::string& value) {
    Parts p = Parts::of(tiny_model());
    p.metadata[field] = value;
    return p.write();
  };
  auto without = [](const std::string& field) {
    Parts p = Parts::of(tiny_model());
    p.metadata.erase(field);
    return p.write();
  };
  expect_error(with("format", "onnx"), "not pvn3d-vk-model");
  expect_error(with("format_version", "7"), "format version 7");
  expect_error(without("voting"), "'voting' is missing");
  expect_error(with("voting", R"({"bandwidth": 0.08, "use_center_filter": true})"),
               "voting.refine_mask");
  expect_error(with("input", R"({"channel_order": "rgba", "fill_depth_holes": false,
      "normals": "sampled", "min_points": 400})"),
               "channel_order must be rgb or bgr");
  expect_error(with("classes", R"(["background", "a"])"), "classes lists 2 names");
  expect_error(with("config", "{"), "'config' is not valid JSON");

  nlohmann::json objects = nlohmann::json::parse(Parts::of(tiny_model()).metadata["objects"]);
  objects[1]["keypoints"].erase(0);
  expect_error(with("objects", objects.dump()), "has 7 keypoints");
  objects = nlohmann::json::parse(Parts::of(tiny_model()).metadata["objects"]);
  objects[0]["corners"][2] = {0.1, "x", 0.2};
  expect_error(with("objects", objects.dump()), "objects[0].corners[2]");
  objects = nlohmann::json::parse(Parts::of(tiny_model()).metadata["objects"]);
  objects[2]["radius"] = -1;
  expect_error(with("objects", objects.dump()), "radius must be positive");
}

TEST(ModelFile, MissingFileIsNamed) {
  try {
    load_model("/nonexistent/model.pvn3d");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/model.pvn3d: cannot open"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace pvn3d

namespace pvn3d {
namespace {

// A model claiming a 65536 x 65536 image (or any size beyond NetworkLimits) is refused when it is
// parsed: nothing of that size is ever allocated (it used to allocate tens of GB in the
// estimator before anything said no).
TEST(ModelFile, AModelClaimingAHugeImageIsRefusedWhenParsed) {
  Parts p = Parts::of(tiny_model());
  nlohmann::json config = nlohmann::json::parse(p.metadata["config"]);
  config["height"] = config["width"] = 65536;
  p.metadata["config"] = config.dump();
  expect_error(p.write(), "image 65536 x 65536 (width x height) must be 1 to 4096 pixels per side");
  config = nlohmann::json::parse(Parts::of(tiny_model()).metadata["config"]);
  config["num_points"] = 1 << 20;
  p.metadata["config"] = config.dump();
  expect_error(p.write(), "num_points = 1048576 is more than the 49152 pvn3d supports");
}

TEST(ModelFile, AbsurdObjectsAndNamesAreRefused) {
  auto with = [](const std::string& field, const std::string& value) {
    Parts p = Parts::of(tiny_model());
    p.metadata[field] = value;
    return p.write();
  };
  const std::string objects_text = Parts::of(tiny_model()).metadata["objects"];
  // A keypoint of 1e30 m made the fit return t = -3.6e28 m.
  nlohmann::json objects = nlohmann::json::parse(objects_text);
  objects[1]["keypoints"][3] = {1e30, 0, 0};
  expect_error(with("objects", objects.dump()),
               "objects[1] (\"cube_2\") keypoint 3 lies 1e+30 m from the centre, more than twice "
               "the diameter");
  objects = nlohmann::json::parse(objects_text);
  objects[0]["radius"] = 60;  // millimetres
  objects[0]["diameter"] = 120;
  expect_error(with("objects", objects.dump()), "larger than a 10 m object (millimetres given");
  // Names with control characters or quotes: refused, the name escaped in the message.
  nlohmann::json classes = nlohmann::json::parse(Parts::of(tiny_model()).metadata["classes"]);
  for (const auto& [name, why] : std::vector<std::pair<std::string, std::string>>{
           {"line\nbreak", "\"line\\x0Abreak\" holds a control character (U+000A)"},
           {std::string("nul\0byte", 8), "\"nul\\x00byte\" holds a control character (U+0000)"},
           {"say \"hi\"", "\"say \\\"hi\\\"\" holds a quote"},
           {"", "\"\" is empty"}}) {
    classes[1] = name;
    expect_error(with("classes", classes.dump()), "classes[1] " + why);
  }
  objects = nlohmann::json::parse(objects_text);
  objects[2]["name"] = "tab\there";
  expect_error(with("objects", objects.dump()),
               "objects[2] (\"tab\\x09here\") name holds a control");
}

TEST(ModelFile, IntegerFieldsOutOfRangeAreNamed) {
  Parts p = Parts::of(tiny_model());
  // 10^12 used to be truncated to a negative int and reported as "must be at least 1".
  p.metadata["input"] = R"({"channel_order": "rgb", "fill_depth_holes": false,
      "normals": "sampled", "min_points": 1000000000000})";
  expect_error(p.write(), "metadata field 'input.min_points' = 1000000000000 is out of range");
  p.metadata["input"] = R"({"channel_order": "rgb", "fill_depth_holes": false,
      "normals": "sampled", "min_points": 5000})";
  expect_error(p.write(), "input.min_points = 5000 must be 1 to the 3072 pixels of the image");
  p.metadata["input"] = R"({"channel_order": "rgb", "fill_depth_holes": false,
      "normals": "sampled", "min_points": 400.5})";
  expect_error(p.write(), "'input.min_points' must be an integer, got 400.5");
}

// pvn3d info prints both counts; the learned one is what PyTorch's parameters() counts. The full
// configuration's is the spec's 38,599,924 (section 2.6, from the official layer shapes).
TEST(ModelFile, LearnedParametersExcludeTheRunningStatistics) {
  const Model m = parse_model(serialize_model(make_random_model(NetworkConfig::full(), 1)), "f");
  EXPECT_EQ(m.learned_parameter_count(), 38599924);
  int64_t statistics = 0;
  for (const auto& [key, t] : m.weights.tensors())
    if (key.ends_with(".running_mean") || key.ends_with(".running_var"))
      statistics += static_cast<int64_t>(t.data.size());
  EXPECT_GT(statistics, 0);
  EXPECT_EQ(m.parameter_count(), m.learned_parameter_count() + statistics);
}

}  // namespace
}  // namespace pvn3d
