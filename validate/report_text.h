// Number formatting shared by the report's markdown (report.cc, paper_tables.cc).
#pragma once

#include <string>

namespace ringsim {

// `v` to `digits` significant digits (printf %g); "-" when it is not finite.
std::string ReportNumber(double v, int digits = 3);

}  // namespace ringsim
