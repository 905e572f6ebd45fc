#include "host/cli/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/io/files.h"

namespace pvn3d::cli {

namespace {

// Margins around the frame, pixels: room for the title above, tick labels and the axis label
// below and left, the legend right.
constexpr int kLeft = 70, kTop = 40, kBottom = 70, kLegendWidth = 210, kRightGap = 20;
constexpr int kSwatchW = 26, kSwatchH = 12, kLegendRow = 22;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.45;
const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kWhite(255, 255, 255);

void check_axis(const Axis& a, const char* which) {
  if (!(a.max > a.min) || !std::isfinite(a.min) || !std::isfinite(a.max))
    throw std::invalid_argument(std::string("chart: the ") + which + " axis range [" +
                                std::to_string(a.min) + ", " + std::to_string(a.max) +
                                "] is empty");
  if (!(a.tick > 0))
    throw std::invalid_argument(std::string("chart: the ") + which + " axis tick must be > 0");
}

std::vector<std::pair<double, std::string>> ticks_of(const Axis& a) {
  std::vector<std::pair<double, std::string>> t;
  const int count = static_cast<int>(std::floor((a.max - a.min) / a.tick + 1e-9));
  for (int i = 0; i <= count; ++i) {
    const double v = a.min + i * a.tick;
    char text[32];
    std::snprintf(text, sizeof text, "%.*f", a.decimals, v);
    t.emplace_back(v, text);
  }
  return t;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = kTextScale,
          int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, kBlack, thickness, cv::LINE_AA);
}

cv::Size text_size(const std::string& s, double scale = kTextScale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &baseline);
}

}  // namespace

cv::Rect plot_area(const Chart& c) {
  const int right = c.width - kLegendWidth - kRightGap;
  return cv::Rect(kLeft, kTop, right - kLeft, c.height - kBottom - kTop);
}

cv::Rect legend_swatch(const Chart& c, size_t i) {
  const cv::Rect area = plot_area(c);
  return cv::Rect(area.x + area.width + kRightGap, area.y + 8 + static_cast<int>(i) * kLegendRow,
                  kSwatchW, kSwatchH);
}

cv::Point to_pixel(const Chart& c, double x, double y) {
  const cv::Rect a = plot_area(c);
  const double fx = std::clamp((x - c.x.min) / (c.x.max - c.x.min), 0.0, 1.0);
  const double fy = std::clamp((y - c.y.min) / (c.y.max - c.y.min), 0.0, 1.0);
  return cv::Point(a.x + static_cast<int>(std::lround(fx * (a.width - 1))),
                   a.y + a.height - 1 - static_cast<int>(std::lround(fy * (a.height - 1))));
}

cv::Mat render_chart(const Chart& c) {
  if (c.width < 320 || c.height < 240)
    throw std::invalid_argument("chart: " + std::to_string(c.width) + " x " +
                                std::to_string(c.height) + " is smaller than 320 x 240");
  check_axis(c.x, "x");
  check_axis(c.y, "y");
  cv::Mat img(c.height, c.width, CV_8UC3, kWhite);
  const cv::Rect a = plot_area(c);
  const int bottom = a.y + a.height - 1, right = a.x + a.width - 1;

  // Grid and ticks.
  for (const auto& [v, label] : ticks_of(c.x)) {
    const int u = to_pixel(c, v, c.y.min).x;
    cv::line(img, {u, a.y}, {u, bottom}, kGrid, 1, cv::LINE_8);
    cv::line(img, {u, bottom}, {u, bottom + 5}, kBlack, 1, cv::LINE_8);
    text(img, label, {u - text_size(label).width / 2, bottom + 20});
  }
  for (const auto& [v, note] : c.x.notes) {
    const int u = to_pixel(c, v, c.y.min).x;
    text(img, note, {u - text_size(note, 0.4).width / 2, bottom + 37}, 0.4);
  }
  for (const auto& [v, label] : ticks_of(c.y)) {
    const int r = to_pixel(c, c.x.min, v).y;
    cv::line(img, {a.x, r}, {right, r}, kGrid, 1, cv::LINE_8);
    cv::line(img, {a.x - 5, r}, {a.x, r}, kBlack, 1, cv::LINE_8);
    text(img, label, {a.x - 8 - text_size(label).width, r + 5});
  }

  // Series: bars first, lines over them.
  for (const Series& s : c.series) {
    if (s.style != SeriesStyle::kBars) continue;
    for (const cv::Point2d& p : s.points) {
      const cv::Point lo = to_pixel(c, p.x - s.bar_width / 2, c.y.min);
      const cv::Point hi = to_pixel(c, p.x + s.bar_width / 2, p.y);
      if (hi.y < lo.y)
        cv::rectangle(img, cv::Point(lo.x, hi.y), cv::Point(hi.x, lo.y), s.colour, cv::FILLED,
                      cv::LINE_8);
    }
  }
  for (const Series& s : c.series) {
    if (s.style != SeriesStyle::kLine || s.points.empty()) continue;
    std::vector<cv::Point> pts;
    for (const cv::Point2d& p : s.points)
      pts.push_back(to_pixel(c, p.x, p.y));
    cv::polylines(img, pts, false, s.colour, s.thickness, cv::LINE_8);
  }

  // The frame over the series, then the labels.
  cv::rectangle(img, {a.x, a.y}, {right, bottom}, kBlack, 1, cv::LINE_8);
  text(img, c.x.label, {a.x + a.width / 2 - text_size(c.x.label).width / 2, c.height - 14});
  {
    // The y label, rotated: drawn into its own strip and turned a quarter left.
    const cv::Size ts = text_size(c.y.label);
    cv::Mat strip(ts.height + 8, ts.width + 4, CV_8UC3, kWhite);
    text(strip, c.y.label, {2, ts.height + 2});
    cv::Mat turned;
    cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int top = std::max(0, a.y + a.height / 2 - turned.rows / 2);
    const int rows = std::min(turned.rows, c.height - top);
    turned(cv::Rect(0, 0, turned.cols, rows)).copyTo(img(cv::Rect(4, top, turned.cols, rows)));
  }
  text(img, c.title, {a.x, a.y - 14}, 0.6, 1);

  // The legend.
  for (size_t i = 0; i < c.series.size(); ++i) {
    const cv::Rect sw = legend_swatch(c, i);
    if (sw.y + sw.height >= c.height) break;
    cv::rectangle(img, sw, c.series[i].colour, cv::FILLED, cv::LINE_8);
    text(img, c.series[i].name, {sw.x + sw.width + 8, sw.y + sw.height});
  }
  return img;
}

void write_png(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> encoded;
  if (!cv::imencode(".png", image, encoded)) throw FileError(path, "OpenCV cannot encode a PNG");
  write_file_atomically(path, std::span<const uint8_t>(encoded.data(), encoded.size()));
}

cv::Scalar series_colour(size_t i) {
  // Tableau's ten colours (BGR) with olive for its grey, which anti-aliased black text also
  // makes: a series colour must never appear but where the series is drawn.
  static const cv::Scalar kColours[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44}, {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {0, 128, 128}, {34, 189, 188}, {207, 190, 23}};
  return kColours[i % std::size(kColours)];
}

}  // namespace pvn3d::cli
