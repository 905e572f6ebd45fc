// Charts as PNG images, drawn with OpenCV (the CLI's one optional dependency, so the library
// stays free of it): a frame with ticks, grid, tick labels and axis labels, a title, series as
// polylines or bars, and a legend to the right of the frame with a colour swatch per series.
// Lines are drawn without anti-aliasing, so every pixel of a series has exactly its colour (the
// tests find curves by colour); text is anti-aliased.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace pvn3d::cli {

struct Axis {
  std::string label;
  double min = 0, max = 1;
  double tick = 0.1;  // a tick and a grid line every `tick` from min
  int decimals = 0;   // of the tick labels
  // x only: (value, text) pairs written in a second row under the tick labels, without a tick
  // (the occlusion chart's instances per bin).
  std::vector<std::pair<double, std::string>> notes;
};

enum class SeriesStyle { kLine, kBars };

struct Series {
  std::string name;   // the legend's text
  cv::Scalar colour;  // BGR
  SeriesStyle style = SeriesStyle::kLine;
  // kLine: the polyline's vertices; kBars: each bar's centre x and height y (from y = axis min).
  std::vector<cv::Point2d> points;
  int thickness = 2;     // kLine, pixels
  double bar_width = 0;  // kBars, data units
};

struct Chart {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  int width = 800, height = 560;
};

// The frame (the data area) of a chart of chart.width x chart.height pixels: data (x.min, y.min)
// is its bottom-left pixel (left, bottom - 1), (x.max, y.max) its top-right (right - 1, top).
cv::Rect plot_area(const Chart& chart);
// The legend's box (right of the frame); the swatch of series i is the filled rectangle
// legend_swatch(chart, i).
cv::Rect legend_swatch(const Chart& chart, size_t series_index);
// Data coordinates to pixel coordinates (x right, y down), linear over plot_area; values outside
// the axes are clamped to the frame.
cv::Point to_pixel(const Chart& chart, double x, double y);

// 8-bit BGR, white background. Throws std::invalid_argument for an empty or inverted axis range
// or a chart smaller than 320 x 240.
cv::Mat render_chart(const Chart& chart);
// PNG-encodes `image` and writes it atomically (host/io/files.h); FileError naming the path.
void write_png(const std::string& path, const cv::Mat& image);

// Distinct colours for series 0, 1, ... (BGR; black is left for the pooled "ALL" series).
cv::Scalar series_colour(size_t index);

}  // namespace pvn3d::cli
