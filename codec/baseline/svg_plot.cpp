#include "codec/baseline/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace nmsh {

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string fmt(double v, int prec = 2) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

// Tick label without trailing zeros ("0.5", "10", "0.02").
std::string tick_label(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

double nice_step(double span, int target) {
  const double raw = span / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

bool usable(double x, double y, bool log_x) { return std::isfinite(x) && std::isfinite(y) && (!log_x || x > 0); }

void marker(std::ostringstream& o, PlotMarker m, double x, double y, const std::string& color) {
  const double r = 4;
  switch (m) {
    case PlotMarker::None: break;
    case PlotMarker::Circle:
      o << "<circle cx=\"" << fmt(x) << "\" cy=\"" << fmt(y) << "\" r=\"" << r << "\" fill=\"" << color << "\"/>\n";
      break;
    case PlotMarker::Square:
      o << "<rect x=\"" << fmt(x - r) << "\" y=\"" << fmt(y - r) << "\" width=\"" << 2 * r << "\" height=\"" << 2 * r
        << "\" fill=\"" << color << "\"/>\n";
      break;
    case PlotMarker::Triangle:
      o << "<polygon points=\"" << fmt(x) << "," << fmt(y - 1.3 * r) << " " << fmt(x - 1.2 * r) << ","
        << fmt(y + r) << " " << fmt(x + 1.2 * r) << "," << fmt(y + r) << "\" fill=\"" << color << "\"/>\n";
      break;
    case PlotMarker::Diamond:
      o << "<polygon points=\"" << fmt(x) << "," << fmt(y - 1.4 * r) << " " << fmt(x + 1.4 * r) << "," << fmt(y)
        << " " << fmt(x) << "," << fmt(y + 1.4 * r) << " " << fmt(x - 1.4 * r) << "," << fmt(y)
        << "\" fill=\"none\" stroke=\"" << color << "\" stroke-width=\"2\"/>\n";
      break;
    case PlotMarker::Cross:
      o << "<path d=\"M" << fmt(x - r) << " " << fmt(y - r) << "L" << fmt(x + r) << " " << fmt(y + r) << "M"
        << fmt(x - r) << " " << fmt(y + r) << "L" << fmt(x + r) << " " << fmt(y - r) << "\" stroke=\"" << color
        << "\" stroke-width=\"2\"/>\n";
      break;
  }
}

}  // namespace

std::string svg_plot(const std::vector<PlotSeries>& series, const PlotOptions& opt) {
  // Data range.
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (const PlotSeries& s : series)
    for (auto [x, y] : s.xy)
      if (usable(x, y, opt.log_x)) {
        xlo = std::min(xlo, x), xhi = std::max(xhi, x);
        ylo = std::min(ylo, y), yhi = std::max(yhi, y);
      }
  if (!(xlo <= xhi)) xlo = opt.log_x ? 0.1 : 0, xhi = opt.log_x ? 10 : 1, ylo = 0, yhi = 1;
  if (opt.x_lo < opt.x_hi) xlo = opt.x_lo, xhi = opt.x_hi;
  else if (opt.log_x) {
    xlo = std::pow(10.0, std::floor(std::log10(xlo) * 4) / 4);  // snap outward to quarter decades
    xhi = std::pow(10.0, std::ceil(std::log10(xhi) * 4) / 4);
    if (xhi <= xlo) xhi = xlo * 10;
  } else {
    const double m = 0.05 * std::max(xhi - xlo, 1e-9);
    xlo -= m, xhi += m;
  }
  const double ystep0 = nice_step(std::max(yhi - ylo, 1e-9), 8);
  if (opt.y_lo < opt.y_hi) ylo = opt.y_lo, yhi = opt.y_hi;
  else ylo = std::floor(ylo / ystep0) * ystep0, yhi = std::ceil(yhi / ystep0) * ystep0;
  if (yhi <= ylo) yhi = ylo + 1;

  const double L = 70, R = 210, T = 40, B = 55;  // margins; the legend sits on the right
  const double pw = opt.width - L - R, ph = opt.height - T - B;
  auto X = [&](double x) {
    const double t = opt.log_x ? (std::log10(x) - std::log10(xlo)) / (std::log10(xhi) - std::log10(xlo))
                               : (x - xlo) / (xhi - xlo);
    return L + t * pw;
  };
  auto Y = [&](double y) { return T + (1 - (y - ylo) / (yhi - ylo)) * ph; };

  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << opt.width << "\" height=\"" << opt.height
    << "\" viewBox=\"0 0 " << opt.width << " " << opt.height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!opt.title.empty())
    o << "<text x=\"" << fmt(L + pw / 2) << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << esc(opt.title)
      << "</text>\n";

  // Grid and ticks.
  o << "<g stroke=\"#ddd\" stroke-width=\"1\">\n";
  std::vector<std::pair<double, bool>> xt;  // value, labelled
  if (opt.log_x) {
    for (double d = std::pow(10.0, std::floor(std::log10(xlo))); d <= xhi * 1.0001; d *= 10)
      for (int m = 1; m <= 9; ++m) {
        const double v = m * d;
        if (v >= xlo * 0.9999 && v <= xhi * 1.0001) xt.push_back({v, m == 1 || m == 2 || m == 5});
      }
  } else {
    const double st = nice_step(xhi - xlo, 8);
    for (double v = std::ceil(xlo / st) * st; v <= xhi + 1e-9 * st; v += st) xt.push_back({v, true});
  }
  for (auto [v, lab] : xt)
    o << "<line x1=\"" << fmt(X(v)) << "\" y1=\"" << T << "\" x2=\"" << fmt(X(v)) << "\" y2=\"" << T + ph
      << "\"" << (lab ? "" : " stroke=\"#f0f0f0\"") << "/>\n";
  const double ystep = nice_step(yhi - ylo, 8);
  std::vector<double> yt;
  for (double v = std::ceil(ylo / ystep) * ystep; v <= yhi + 1e-9 * ystep; v += ystep) yt.push_back(v);
  for (double v : yt)
    o << "<line x1=\"" << L << "\" y1=\"" << fmt(Y(v)) << "\" x2=\"" << L + pw << "\" y2=\"" << fmt(Y(v))
      << "\"/>\n";
  o << "</g>\n";
  o << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#333\"/>\n";
  for (auto [v, lab] : xt)
    if (lab)
      o << "<text x=\"" << fmt(X(v)) << "\" y=\"" << T + ph + 16 << "\" text-anchor=\"middle\">" << tick_label(v)
        << "</text>\n";
  for (double v : yt)
    o << "<text x=\"" << L - 6 << "\" y=\"" << fmt(Y(v) + 4) << "\" text-anchor=\"end\">" << tick_label(v)
      << "</text>\n";
  o << "<text x=\"" << fmt(L + pw / 2) << "\" y=\"" << opt.height - 12 << "\" text-anchor=\"middle\">"
    << esc(opt.x_label) << "</text>\n";
  o << "<text transform=\"translate(18," << fmt(T + ph / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << esc(opt.y_label) << "</text>\n";

  // Series, clipped to the plot area.
  o << "<defs><clipPath id=\"plot\"><rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\"" << ph
    << "\"/></clipPath></defs>\n<g clip-path=\"url(#plot)\">\n";
  for (const PlotSeries& s : series) {
    if (s.line) {
      std::string pts;
      for (auto [x, y] : s.xy)
        if (usable(x, y, opt.log_x)) pts += fmt(X(x)) + "," + fmt(Y(y)) + " ";
      if (!pts.empty())
        o << "<polyline points=\"" << pts << "\" fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"2\""
          << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
    }
    for (auto [x, y] : s.xy)
      if (usable(x, y, opt.log_x)) marker(o, s.marker, X(x), Y(y), s.color);
  }
  o << "</g>\n";

  // Legend.
  double ly = T + 10;
  for (const PlotSeries& s : series) {
    if (s.label.empty()) continue;
    const double lx = L + pw + 16;
    if (s.line)
      o << "<line x1=\"" << lx << "\" y1=\"" << fmt(ly) << "\" x2=\"" << lx + 28 << "\" y2=\"" << fmt(ly)
        << "\" stroke=\"" << s.color << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"6,4\"" : "")
        << "/>\n";
    marker(o, s.marker, lx + 14, ly, s.color);
    o << "<text x=\"" << lx + 36 << "\" y=\"" << fmt(ly + 4) << "\">" << esc(s.label) << "</text>\n";
    ly += 20;
  }
  o << "</svg>\n";
  return o.str();
}

bool write_svg_plot(const std::string& path, const std::vector<PlotSeries>& series, const PlotOptions& options,
                    std::string* error) {
  const std::string svg = svg_plot(series, options);
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    *error = path + ": cannot open for writing";
    return false;
  }
  const bool ok = std::fwrite(svg.data(), 1, svg.size(), f) == svg.size();
  if (std::fclose(f) != 0 || !ok) {
    *error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace nmsh
