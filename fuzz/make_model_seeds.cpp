// Writes the model-file fuzzer's seed corpus: a valid model of a micro configuration (every
// width 1, so the file is a few KB and the fuzzer's mutations reach the header and metadata)
// and a few damaged variants. Usage: make_model_seeds DIR
#include <cstdio>
#include <fstream>
#include <string>

#include "host/model_file.h"

namespace {

pvn3d::NetworkConfig micro() {
  pvn3d::NetworkConfig c;
  c.name = "micro";
  c.height = 8;
  c.width = 8;
  c.num_points = 8;
  c.num_classes = 2;
  c.num_keypoints = 2;
  c.resnet = {1, {1, 1, 1, 1}, {1, 1, 1, 1}};
  c.psp = {{1}, 1, {1, 1, 1}, 1};
  c.pointnet.input_features = 6;
  c.pointnet.sa.clear();
  for (int n : {4, 3, 2, 1})
    c.pointnet.sa.push_back({n, {{0.1f, 2, {1}}}});
  c.pointnet.fp = {{1}, {1}, {1}, {1}};
  c.fusion = {1, 1, 1};
  c.heads = {{1}, {1}, {1}};
  c.validate();
  return c;
}

void write(const std::string& path, const std::vector<std::byte>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_model_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::vector<std::byte> valid = pvn3d::serialize_model(pvn3d::make_random_model(micro(), 3));
  write(dir + "/valid_micro.pvn3d", valid);
  write(dir + "/truncated_micro.pvn3d",
        std::vector<std::byte>(valid.begin(), valid.begin() + valid.size() / 2));
  std::vector<std::byte> header_only(valid.begin(), valid.begin() + 8 + 64);
  write(dir + "/header_prefix.pvn3d", header_only);
  std::printf("wrote 3 seeds (%zu bytes valid) to %s\n", valid.size(), dir.c_str());
  return 0;
}
