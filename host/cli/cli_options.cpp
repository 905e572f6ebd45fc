#include "host/cli/cli_options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace pvn3d::cli {

namespace {

std::string got(const std::string& v) {
  return ", got '" + v + "'";
}

std::string number_text(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

bool parse_decimal(const std::string& v, long long& x) {
  if (v.empty()) return false;
  char* end = nullptr;
  errno = 0;
  x = std::strtoll(v.c_str(), &end, 10);
  return *end == '\0' && errno == 0 && !std::isspace(static_cast<unsigned char>(v[0]));
}

bool parse_finite(const std::string& v, double& x) {
  if (v.empty() || std::isspace(static_cast<unsigned char>(v[0]))) return false;
  char* end = nullptr;
  x = std::strtod(v.c_str(), &end);
  return *end == '\0' && std::isfinite(x);
}

// The full name of the command that failed: the app and its selected subcommands.
std::string command_name(const CLI::App& app) {
  std::string name = app.get_name();
  for (const CLI::App* sub : app.get_subcommands())
    name += " " + command_name(*sub);
  return name;
}

// CLI11's messages, said the way this project says them: "OPTION: what is wrong".
std::string describe(const CLI::App& app, const CLI::ParseError& e) {
  const std::string m = e.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    std::vector<std::string> extras = app.remaining();
    for (const CLI::App* sub : app.get_subcommands())
      for (const std::string& r : sub->remaining())
        extras.push_back(r);
    if (!extras.empty()) {
      const std::string& x = extras.front();
      return x.rfind("-", 0) == 0 ? x + ": unknown option" : "'" + x + "': unexpected argument";
    }
    return m;
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    if (m.rfind("A subcommand", 0) == 0) return "a mode is required (--help lists them)";
    const std::string suffix = " is required";
    if (m.size() > suffix.size() && m.compare(m.size() - suffix.size(), suffix.size(), suffix) == 0)
      return m.substr(0, m.size() - suffix.size()) + ": required, not given";

    return m;
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    // "--points: 1 required N missing"
    const size_t colon = m.find(": ");
    if (colon != std::string::npos && m.find(" missing", colon) != std::string::npos)
      return m.substr(0, colon) + ": needs a value";
    return m;
  }
  if (dynamic_cast<const CLI::ExcludesError*>(&e)) {
    // "--model excludes --predictor"
    const size_t at = m.find(" excludes ");
    if (at != std::string::npos)
      return m.substr(0, at) + ": cannot be combined with " + m.substr(at + 10);
    return m;
  }
  if (dynamic_cast<const CLI::RequiresError*>(&e)) {
    const size_t at = m.find(" requires ");
    if (at != std::string::npos) return m.substr(0, at) + ": needs " + m.substr(at + 10);
    return m;
  }
  return m;  // ValidationError already reads "OPTION: expected ..., got '...'"
}

}  // namespace

void configure_app(CLI::App& app, const std::string& footer) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.get_formatter()->column_width(34);
  std::string f = footer;
  if (!f.empty() && f.back() != '\n') f += "\n";
  app.footer(f);
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::cerr << option_error_message(command_name(app), describe(app, e)) << "\n";
    return kExitUsage;
  }
  return std::nullopt;
}

std::string option_error_message(const std::string& tool, const std::string& what) {
  return tool + ": " + what + " (see '" + tool + " --help')";
}

CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) -> std::string {
        long long x = 0;
        if (!parse_decimal(v, x) || x < lo || x > hi)
          return "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
                 got(v);
        v = std::to_string(x);  // what CLI11 converts: no octal or hex reading of "010", "0x1"
        return "";
      },
      "");
}

CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) -> std::string {
        double x = 0;
        if (!parse_finite(v, x) || x < lo || x > hi)
          return "expected a number in [" + number_text(lo) + ", " + number_text(hi) + "]" + got(v);
        return "";
      },
      "");
}

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        double x = 0;
        if (!parse_finite(v, x) || !(x > 0)) return "expected a positive number" + got(v);
        return "";
      },
      "");
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        double x = 0;
        if (!parse_finite(v, x)) return "expected a finite number" + got(v);
        return "";
      },
      "");
}

CLI::Validator one_of(const std::vector<std::string>& choices) {
  return CLI::Validator(
      [choices](std::string& v) -> std::string {
        for (const std::string& c : choices)
          if (v == c) return "";
        std::string list;
        for (size_t i = 0; i < choices.size(); ++i)
          list += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
        return "expected " + list + got(v);
      },
      "");
}

CLI::Validator image_size() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        const size_t x = v.find('x');
        long long a = 0, b = 0;
        if (x == std::string::npos || !parse_decimal(v.substr(0, x), a) ||
            !parse_decimal(v.substr(x + 1), b) || a <= 0 || b <= 0 || a > 1 << 20 || b > 1 << 20)
          return "expected two positive integers joined by 'x', e.g. 128x96" + got(v);
        return "";
      },
      "");
}

std::vector<double> parse_number_list(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double x = 0;
    if (!parse_finite(item, x))
      throw UsageError(option, "expected comma-separated numbers" + got(text));
    out.push_back(x);
  }
  if (out.empty() || text.back() == ',')
    throw UsageError(option, "expected comma-separated numbers" + got(text));
  return out;
}

std::pair<int, int> parse_image_size(const std::string& text) {
  const size_t x = text.find('x');
  long long a = 0, b = 0;
  if (x == std::string::npos || !parse_decimal(text.substr(0, x), a) ||
      !parse_decimal(text.substr(x + 1), b) || a <= 0 || b <= 0 || a > 1 << 20 || b > 1 << 20)
    throw UsageError("size", "expected two positive integers joined by 'x'" + got(text));
  return {static_cast<int>(a), static_cast<int>(b)};
}

}  // namespace pvn3d::cli
