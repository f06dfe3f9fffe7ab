// The error budget's part of a sweep's report (validate/error_budget.h): its markdown section
// and one stacked-bar plot per detector.
//
// Each source's `alone` (mean error with only it on minus the ideal lab's) is shown with its
// 95 % bootstrap interval; a source whose interval holds 0 is "not resolved". The plot stacks,
// per detector and error kind, the ideal lab's mean and each source's `alone` (those above 0;
// the unresolved ones pale) beside the whole lab's measured mean, and below the stack each
// source's interval as a whisker about 0.
#pragma once

#include <string>
#include <vector>

#include "validate/error_budget.h"

namespace ringsim {

struct ErrorBudgetPlot {
  std::string file;     // e.g. "error_budget_ring.svg"
  std::string svg;      // the whole SVG document
  std::string caption;  // one paragraph for the report
};

// "## Error budget" and a sub-section per detector.
std::string ErrorBudgetReportMarkdown(const ErrorBudget& budget);

// One plot per detector, in the detectors' order.
std::vector<ErrorBudgetPlot> ErrorBudgetPlots(const ErrorBudget& budget);

// "resolved" / "not resolved" / "-" (no interval) for one source's one error kind.
std::string ResolvedWord(const ErrorBudgetShare& share);

}  // namespace ringsim
