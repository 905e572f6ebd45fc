// A small command-line parser for the subcommands: "--name value" options, "--name" flags and
// positional arguments, every option declared up front so a typo is an error, not ignored.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pvn3d::cli {

class Args {
 public:
  // `options` maps each "--name" to whether it takes a value. Throws std::runtime_error naming
  // the command for an unknown option or a missing value.
  Args(const std::string& command, int argc, char** argv,
       const std::map<std::string, bool>& options);

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::optional<std::string> get(const std::string& name) const;  // the last value given
  std::string get(const std::string& name, const std::string& fallback) const;
  std::vector<std::string> all(const std::string& name) const;  // every value, in order
  long long integer(const std::string& name, long long fallback, long long lo, long long hi) const;
  double number(const std::string& name, double fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::string command_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
};

// "a,b,c" -> numbers; throws naming the option.
std::vector<double> parse_number_list(const std::string& option, const std::string& text);

}  // namespace pvn3d::cli
