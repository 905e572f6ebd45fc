#include "host/cli/args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace pvn3d::cli {

Args::Args(const std::string& command, int argc, char** argv,
           const std::map<std::string, bool>& options)
    : command_(command) {
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--", 0) != 0 || a == "--") {
      positional_.push_back(a);
      continue;
    }
    auto it = options.find(a);
    if (it == options.end()) {
      throw std::runtime_error(command_ + ": unknown option '" + a + "' (see 'pvn3d help')");
    }
    if (!it->second) {
      values_[a].push_back("");
      continue;
    }
    if (i + 1 >= argc) throw std::runtime_error(command_ + ": " + a + " needs a value");
    values_[a].push_back(argv[++i]);
  }
}

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second.back();
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
  return get(name).value_or(fallback);
}

std::vector<std::string> Args::all(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

long long Args::integer(const std::string& name, long long fallback, long long lo,
                        long long hi) const {
  const auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || errno != 0 || x < lo || x > hi) {
    throw std::runtime_error(command_ + ": " + name + " " + *v + ": expected an integer in [" +
                             std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return x;
}

double Args::number(const std::string& name, double fallback) const {
  const auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double x = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || !std::isfinite(x)) {
    throw std::runtime_error(command_ + ": " + name + " " + *v + ": expected a number");
  }
  return x;
}

std::vector<double> parse_number_list(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x)) {
      throw std::runtime_error(option + " " + text + ": expected comma-separated numbers");
    }
    out.push_back(x);
  }
  return out;
}

}  // namespace pvn3d::cli
