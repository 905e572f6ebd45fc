// A progress line on stderr for long commands: frames done, frames per second and time left.
// On a terminal it redraws one line (at most 10 times a second); otherwise (a log, ctest) it
// prints a line at every 10%.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace pvn3d::cli {

class Progress {
 public:
  Progress(std::string label, size_t total);
  void update(size_t done);
  void finish();  // the final line, with the total time

 private:
  void draw(size_t done, bool final);

  std::string label_;
  size_t total_;
  bool tty_;
  int last_decile_ = -1;
  size_t last_done_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace pvn3d::cli
