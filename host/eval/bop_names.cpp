#include "host/eval/bop_names.h"

namespace pvn3d::bop {

namespace {

bool alnum(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
}

std::string keep_alnum(const std::string& s) {
  std::string out;
  for (char c : s)
    if (alnum(c)) out += c;
  return out;
}

}  // namespace

std::string toolkit_dataset_name(const std::string& folder_name) {
  const std::string n = keep_alnum(folder_name);
  return n.empty() ? "dataset" : n;
}

std::string toolkit_split_name(const std::string& split_folder, bool* exact) {
  const size_t u = split_folder.find('_');
  const std::string split = keep_alnum(split_folder.substr(0, u));
  const std::string type = u == std::string::npos ? "" : keep_alnum(split_folder.substr(u + 1));
  const std::string out = (split.empty() ? "split" : split) + (type.empty() ? "" : "-" + type);
  if (exact) {
    const std::string folder = (split.empty() ? "split" : split) + (type.empty() ? "" : "_" + type);
    *exact = folder == split_folder;
  }
  return out;
}

std::string results_csv_name(const std::string& dataset_folder_name, const std::string& split) {
  return "pvn3dvk_" + toolkit_dataset_name(dataset_folder_name) + "-" + toolkit_split_name(split) +
         ".csv";
}

}  // namespace pvn3d::bop
