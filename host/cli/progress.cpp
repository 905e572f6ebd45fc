#include "host/cli/progress.h"

#include <unistd.h>

#include <cstdio>

namespace pvn3d::cli {

namespace {
std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}
}  // namespace

Progress::Progress(std::string label, size_t total)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void Progress::update(size_t done) {
  last_done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100) && done < total_) return;
    last_draw_ = now;
    draw(done, false);
    return;
  }
  const int decile = total_ ? static_cast<int>(10 * done / total_) : 10;
  if (decile == last_decile_) return;
  last_decile_ = decile;
  draw(done, false);
}

void Progress::finish() {
  draw(last_done_, true);
}

void Progress::draw(size_t done, bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fps = elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
  const int width = 30;
  const int filled = total_ ? static_cast<int>(width * done / total_) : width;
  std::string bar(static_cast<size_t>(filled), '#');
  bar += std::string(static_cast<size_t>(width - filled), '.');
  const std::string tail =
      final ? "time " + clock_text(elapsed)
            : "left " + (fps > 0 ? clock_text(static_cast<double>(total_ - done) / fps) : "?");
  std::fprintf(stderr, "%s%s [%s] %zu/%zu frames  %.1f fps  %s%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), done, total_, fps, tail.c_str(), tty_ && !final ? "   " : "\n");
  std::fflush(stderr);
}

}  // namespace pvn3d::cli
