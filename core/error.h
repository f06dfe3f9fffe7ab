// Errors and invariant checks.
//
// Three kinds of failure (STYLE.md rule 4):
//  - a bug: RINGSIM_CHECK* aborts and prints both operands;
//  - bad input (file, config, command line): throw ringsim::Error whose message reads
//    `file:key: what is wrong`; only tools/ catches it;
//  - an expected outcome (no marker, degenerate fit): std::nullopt plus a counted reason.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace ringsim {

// Bad input. The message is one line: "<file>:<key>: <what>" (file or key may be empty).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  Error(const std::string& file, const std::string& key, const std::string& what)
      : std::runtime_error(Format(file, key, what)) {}

  static std::string Format(const std::string& file, const std::string& key,
                            const std::string& what);
};

namespace internal {
[[noreturn]] void CheckFailed(const char* file, int line, const std::string& message);

template <typename A, typename B>
std::string OperandsMessage(const char* expr, const A& a, const B& b) {
  std::ostringstream out;
  out << "Check failed: " << expr << " (" << a << " vs. " << b << ")";
  return out.str();
}
}  // namespace internal

}  // namespace ringsim

#define RINGSIM_CHECK(cond)                                                      \
  do {                                                                           \
    if (!(cond)) ::ringsim::internal::CheckFailed(__FILE__, __LINE__,            \
                                                  "Check failed: " #cond);       \
  } while (0)

#define RINGSIM_CHECK_OP(op, a, b)                                               \
  do {                                                                           \
    const auto& ringsim_check_a = (a);                                           \
    const auto& ringsim_check_b = (b);                                           \
    if (!(ringsim_check_a op ringsim_check_b))                                   \
      ::ringsim::internal::CheckFailed(                                          \
          __FILE__, __LINE__,                                                    \
          ::ringsim::internal::OperandsMessage(#a " " #op " " #b, ringsim_check_a, \
                                               ringsim_check_b));                \
  } while (0)

#define RINGSIM_CHECK_EQ(a, b) RINGSIM_CHECK_OP(==, a, b)
#define RINGSIM_CHECK_NE(a, b) RINGSIM_CHECK_OP(!=, a, b)
#define RINGSIM_CHECK_LT(a, b) RINGSIM_CHECK_OP(<, a, b)
#define RINGSIM_CHECK_LE(a, b) RINGSIM_CHECK_OP(<=, a, b)
#define RINGSIM_CHECK_GT(a, b) RINGSIM_CHECK_OP(>, a, b)
#define RINGSIM_CHECK_GE(a, b) RINGSIM_CHECK_OP(>=, a, b)
