// Range checks of options that say which key is wrong and why.
//
// Every Options struct of the detectors has `void CheckInto(OptionCheck*) const`, which
// records its first violated range as (key, reason). A factory reads user values without
// ranges of its own and turns the first violation into the project's Error
// (`file:key: must be < 1, got 1`), so the accepted ranges live in one place and no user value
// can reach a CHECK; code that receives options from code (a bug when they are out of range)
// uses RINGSIM_CHECK_OPTIONS, which aborts naming the key and the reason.
#pragma once

#include <sstream>
#include <string>

#include "core/error.h"

namespace ringsim {

class OptionCheck {
 public:
  bool ok() const { return key_.empty(); }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

  // Records `key: reason` unless an earlier violation was recorded.
  void Fail(const std::string& key, const std::string& reason) {
    if (ok()) {
      key_ = key;
      reason_ = reason;
    }
  }
  template <typename T>
  void AtLeast(const std::string& key, T value, T bound) {
    if (!(value >= bound)) Fail(key, "must be >= " + Str(bound) + ", got " + Str(value));
  }
  template <typename T>
  void Above(const std::string& key, T value, T bound) {
    if (!(value > bound)) Fail(key, "must be > " + Str(bound) + ", got " + Str(value));
  }
  template <typename T>
  void AtMost(const std::string& key, T value, T bound) {
    if (!(value <= bound)) Fail(key, "must be <= " + Str(bound) + ", got " + Str(value));
  }
  template <typename T>
  void Below(const std::string& key, T value, T bound) {
    if (!(value < bound)) Fail(key, "must be < " + Str(bound) + ", got " + Str(value));
  }
  // [lo, hi]
  template <typename T>
  void Within(const std::string& key, T value, T lo, T hi) {
    if (!(value >= lo && value <= hi)) {
      Fail(key, "must be in [" + Str(lo) + ", " + Str(hi) + "], got " + Str(value));
    }
  }

 private:
  template <typename T>
  static std::string Str(T v) {
    std::ostringstream out;
    out << v;
    return out.str();
  }
  std::string key_, reason_;
};

// The first violation of `options.CheckInto` as an Error naming `file` and the key; nothing
// when the options are in range.
template <typename Options>
void ThrowIfInvalid(const Options& options, const std::string& file = "") {
  OptionCheck check;
  options.CheckInto(&check);
  if (!check.ok()) throw Error(file, check.key(), check.reason());
}

namespace internal {
template <typename Options>
void CheckOptionsOrDie(const Options& options, const char* expr, const char* file, int line) {
  OptionCheck check;
  options.CheckInto(&check);
  if (!check.ok()) {
    CheckFailed(file, line, std::string("Check failed: ") + expr + ": " + check.key() + ": " + check.reason());
  }
}
}  // namespace internal

// Runs an options struct's own `check` (its cross-field ranges, max against min), which
// throws Error naming the key; options read from a section of a larger file (an
// experiment's `options:`) get the section's key path added, so the message says where.
template <typename Check>
void CheckInSection(const std::string& section_key_path, Check check) {
  try {
    check();
  } catch (const Error& e) {
    if (section_key_path.empty()) throw;
    throw Error(std::string(e.what()) + " (in " + section_key_path + ")");
  }
}

}  // namespace ringsim

// Aborts (a bug: options from code out of range) naming the expression, the key and the
// reason, e.g. "Check failed: options: small.scale: must be in [2, 4], got 5".
#define RINGSIM_CHECK_OPTIONS(options) \
  ::ringsim::internal::CheckOptionsOrDie((options), #options, __FILE__, __LINE__)
