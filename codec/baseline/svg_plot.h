// A small SVG line/scatter plot writer for benchmark results (PSNR against bits per
// vertex): several series, each a polyline and/or markers, axes with ticks, a legend.
// No dependencies; the output is a self-contained SVG 1.1 document.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace nmsh {

enum class PlotMarker { None, Circle, Square, Triangle, Diamond, Cross };

struct PlotSeries {
  std::string label;                           // legend text (empty: not in the legend)
  std::string color = "#1f77b4";               // any SVG colour
  std::vector<std::pair<double, double>> xy;   // drawn in the given order
  bool line = true;                            // join the points
  bool dashed = false;
  PlotMarker marker = PlotMarker::Circle;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  bool log_x = true;      // x axis in decades (bits/vertex span two or three of them)
  int width = 860, height = 560;
  // Axis ranges; lo >= hi: fit the data (with a margin; log axes snap to 1-2-5 ticks).
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;
};

// The SVG text. Points with non-finite coordinates (or x <= 0 on a log axis) are skipped.
std::string svg_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

// Writes svg_plot(...) to `path`; false with a one-line message on failure.
bool write_svg_plot(const std::string& path, const std::vector<PlotSeries>& series, const PlotOptions& options,
                    std::string* error);

}  // namespace nmsh
