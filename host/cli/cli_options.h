// Command-line options of `pvn3d` and of every bench tool, on CLI11 (Debian's libcli11-dev). This
// file decides how a value is validated and how an option error reads, so that every tool says
// the same kind of thing the same way:
//
//   pvn3d estimate: --points: expected an integer in [0, 49152], got '2000000'
//   (see 'pvn3d estimate --help')
//
// and exits with kExitUsage. Values are checked by the validators below before CLI11 converts
// them: integers are strictly decimal (CLI11 alone would read "010" as octal 8), numbers finite.
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "runtime/error.h"

namespace pvn3d::cli {

// The exit statuses of `pvn3d` and the bench tools (`pvn3d help`, docs/inputs.md).
enum ExitStatus : int {
  kExitOk = 0,        // done
  kExitError = 1,     // an input, the model, the device or an output failed; the message says which
  kExitUsage = 2,     // a bad command line: unknown option, bad value, missing or clashing options
  kExitUnusable = 3,  // pvn3d estimate: the frame holds too little to estimate (reason printed)
};

// A bad option, or a bad combination of options, found after parsing: printed like CLI11's
// option errors ("OPTION: what is wrong") and ends the process with kExitUsage.
class UsageError : public Error {
 public:
  UsageError(const std::string& option, const std::string& problem)
      : Error(option + ": " + problem) {}
};

// Sets the conventions every tool shares on a new CLI::App: --help, the last value of an option
// given twice wins (as before CLI11), and a footer with the exit statuses.
void configure_app(CLI::App& app, const std::string& footer = "");

// Parses argv[1..argc) (argv[0] is the program or command name). Returns the exit status when the
// process should end now: kExitOk after --help (usage on stdout), kExitUsage after an option error
// (the message on stderr). std::nullopt: go on.
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv);

// "TOOL: OPTION: what is wrong" for an error of parse_command_line or a UsageError, with the hint
// where the options are listed.
std::string option_error_message(const std::string& tool, const std::string& what);

// Validators. Each message reads "expected ..., got 'VALUE'"; CLI11 prefixes the option.
// integer_in rewrites the value it accepts in plain decimal, so attach it with ->transform()
// (->check() would validate a copy and leave "010" for CLI11 to read as octal).
CLI::Validator integer_in(long long lo, long long hi);
CLI::Validator number_in(double lo, double hi);  // finite, lo <= x <= hi
CLI::Validator positive_number();                // finite, > 0
CLI::Validator finite_number();
CLI::Validator one_of(const std::vector<std::string>& choices);
CLI::Validator image_size();  // "AxB", two positive integers (the order is the option's)

// A value that `parse` (a function of the string that throws std::exception for a bad one, such as
// kernels::parse_gemm_variant) accepts; its message becomes the option error.
template <typename Parse>
CLI::Validator accepted_by(Parse parse) {
  return CLI::Validator(
      [parse](std::string& v) -> std::string {
        try {
          parse(v);
        } catch (const std::exception& e) {
          return e.what();
        }
        return "";
      },
      "");
}

// Runs the body of a tool after its options are parsed, with the exit statuses above: a
// UsageError is an option error (kExitUsage), any other exception kExitError, both printed on
// stderr prefixed by `tool`.
template <typename Body>
int run_tool(const std::string& tool, Body body) {
  try {
    const int status = body();
    // What the tool printed reaches its reader even if the process is then ended without
    // flushing (a leak checker's report ends it with _exit, which drops buffered stdout).
    std::cout.flush();
    return status;
  } catch (const UsageError& e) {
    std::cerr << option_error_message(tool, e.what()) << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kExitError;
  }
}

// "a,b,c" -> numbers; throws UsageError naming the option.
std::vector<double> parse_number_list(const std::string& option, const std::string& text);
// "AxB" -> {A, B}, validated by image_size().
std::pair<int, int> parse_image_size(const std::string& text);

}  // namespace pvn3d::cli
