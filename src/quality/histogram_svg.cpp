#include "curvemesh/quality/histogram_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace curvemesh {
namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// printf into a std::string (numbers only go through "%g"/"%.1f": locale-independent digits here).
template <class... A>
std::string format(const char* pattern, A... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

// A round tick step (1, 2 or 5 times a power of ten) giving at most ~6 ticks up to `top`.
long tick_step(long top) {
  long step = 1;
  while (true) {
    for (const long m : {1L, 2L, 5L})
      if (top <= 6 * m * step) return m * step;
    step *= 10;
  }
}

}  // namespace

std::string histogram_svg(const Histogram& histogram, const std::string& title, const HistogramSvgOptions& o,
                          const Histogram* before) {
  if (before && before->size() != histogram.size()) before = nullptr;
  const double W = o.width, H = o.height;
  const double left = 70, right = 20, top = 50, bottom = 70;
  const double plot_w = W - left - right, plot_h = H - top - bottom;
  long max_count = 0, total = 0;
  for (const auto& bin : histogram) max_count = std::max(max_count, bin.second), total += bin.second;
  if (before)
    for (const auto& bin : *before) max_count = std::max(max_count, bin.second);
  const long step = tick_step(std::max(1L, max_count));
  const long y_top = std::max(1L, (max_count + step - 1) / step) * step;
  const auto y_of = [&](double count) { return top + plot_h * (1 - count / y_top); };

  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += format("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%d\" height=\"%d\" "
              "viewBox=\"0 0 %d %d\" font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\">\n",
              o.width, o.height, o.width, o.height);
  s += "<title>" + xml_escape(title) + "</title>\n";
  s += format("<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" fill=\"white\"/>\n", o.width, o.height);
  s += format("<text x=\"%.1f\" y=\"28\" font-size=\"16\" font-weight=\"bold\" text-anchor=\"middle\">", W / 2) +
       xml_escape(title) + "</text>\n";

  // Grid lines and y ticks.
  s += "<g font-size=\"11\" text-anchor=\"end\" fill=\"#333\">\n";
  for (long v = 0; v <= y_top; v += step) {
    const double y = y_of(static_cast<double>(v));
    s += format("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\" stroke-width=\"1\"/>\n", left,
                y, left + plot_w, y);
    s += format("<text x=\"%.1f\" y=\"%.1f\">%ld</text>\n", left - 6, y + 4, v);
  }
  s += "</g>\n";

  // Bars with their counts, and the bin labels below.
  const double slot = histogram.empty() ? plot_w : plot_w / static_cast<double>(histogram.size());
  const double bar_w = before ? slot * 0.4 : slot * 0.8;
  const auto bar = [&](double x, long count, const char* color, const std::string& label) {
    const double y = y_of(static_cast<double>(count));
    s += format("<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\">", x, y, bar_w,
                top + plot_h - y, color);
    s += "<title>" + xml_escape(label) + format(": %ld</title></rect>\n", count);
    s += format("<text x=\"%.1f\" y=\"%.1f\" font-size=\"11\" text-anchor=\"middle\">%ld</text>\n", x + bar_w / 2,
                y - 4, count);
  };
  if (before) {
    s += "<g class=\"before\">\n";
    for (std::size_t b = 0; b < before->size(); ++b)
      bar(left + slot * static_cast<double>(b) + slot * 0.1, (*before)[b].second, "#b0b0b0",
          "before: " + (*before)[b].first);
    s += "</g>\n";
    s += format("<rect x=\"%.1f\" y=\"36\" width=\"12\" height=\"10\" fill=\"#b0b0b0\"/>"
                "<text x=\"%.1f\" y=\"45\" font-size=\"11\">before optimisation</text>\n",
                left + plot_w - 260, left + plot_w - 244);
    s += format("<rect x=\"%.1f\" y=\"36\" width=\"12\" height=\"10\" fill=\"#4c78a8\"/>"
                "<text x=\"%.1f\" y=\"45\" font-size=\"11\">after</text>\n",
                left + plot_w - 110, left + plot_w - 94);
  }
  s += "<g class=\"bars\">\n";
  for (std::size_t b = 0; b < histogram.size(); ++b) {
    const auto& [label, count] = histogram[b];
    const double x = left + slot * static_cast<double>(b) + (before ? slot * 0.5 : (slot - bar_w) / 2);
    bar(x, count, label == "<=0" ? "#d62728" : "#4c78a8", label);
    const double label_x = left + slot * static_cast<double>(b) + slot / 2;
    s += format("<text x=\"%.1f\" y=\"%.1f\" font-size=\"10\" text-anchor=\"middle\">", label_x,
                top + plot_h + 16) +
         xml_escape(label) + "</text>\n";
  }
  s += "</g>\n";

  // Axes and their titles.
  s += format("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\" stroke-width=\"1.5\"/>\n", left,
              top, left, top + plot_h);
  s += format("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\" stroke-width=\"1.5\"/>\n", left,
              top + plot_h, left + plot_w, top + plot_h);
  s += format("<text x=\"%.1f\" y=\"%.1f\" font-size=\"12\" text-anchor=\"middle\">", left + plot_w / 2, H - 22) +
       xml_escape(o.x_label) + format(" (%ld elements)</text>\n", total);
  s += format("<text x=\"18\" y=\"%.1f\" font-size=\"12\" text-anchor=\"middle\" "
              "transform=\"rotate(-90 18 %.1f)\">",
              top + plot_h / 2, top + plot_h / 2) +
       xml_escape(o.y_label) + "</text>\n";
  s += "</svg>\n";
  return s;
}

}  // namespace curvemesh
