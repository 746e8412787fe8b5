// The scaled-Jacobian histogram (quality/report.h) as a standalone SVG bar chart: one bar per bin
// in the given order, its count above it, the "<=0" bin (invalid elements) in red, a y axis with
// round ticks, axis titles and `title` on top. Pure function; write the string with
// io::write_file_atomically, or convert it to PNG with e.g. rsvg-convert.
#pragma once

#include <string>

#include "curvemesh/quality/report.h"

namespace curvemesh {

struct HistogramSvgOptions {
  int width = 760;   // pixels (the SVG's width/height attributes and viewBox)
  int height = 420;
  std::string x_label = "scaled Jacobian  S_J = min det J / max det J";
  std::string y_label = "elements";
};

/// SVG 1.1 document (UTF-8, XML-escaped text) of `histogram`. An empty histogram gives empty axes.
/// With `before` (same bins), each bin gets two bars, before (grey) and after (`histogram`), and a legend.
std::string histogram_svg(const Histogram& histogram, const std::string& title,
                          const HistogramSvgOptions& options = {}, const Histogram* before = nullptr);

}  // namespace curvemesh
