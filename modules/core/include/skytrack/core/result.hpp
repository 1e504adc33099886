#pragma once
// Result and error types for everything fallible that crosses a module boundary.
// Library code never exits or prints: it returns a Result whose Error names what was wrong.
// (C++23 std::expected is not available with GCC 12 in C++20 mode; this is its small subset.)

#include <string>
#include <utility>
#include <variant>

#include "skytrack/core/check.hpp"

namespace skytrack {

enum class ErrorCode {
  kInvalidArgument,   // a parameter or input value outside its allowed range
  kNotFound,          // a file, key, tracker name, ... that does not exist
  kParseError,        // a file or packet that exists but cannot be read as its format
  kIoError,           // the OS or a codec failed to read or write
  kUnsupported,       // a valid request this build cannot serve
  kFailedPrecondition,// called in the wrong state (e.g. update() before init())
  kInternal,          // a broken invariant we could still report
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;  // human readable, names the offending thing (file, key, value, range)

  [[nodiscard]] std::string describe() const { return std::string(to_string(code)) + ": " + message; }
};

inline Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}          // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}      // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  // The value; SKYTRACK_CHECK fails (in every build type) on an error.
  T& value() & { check_value(); return std::get<0>(v_); }
  const T& value() const& { check_value(); return std::get<0>(v_); }
  T&& value() && { check_value(); return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // The error; SKYTRACK_CHECK fails on a value.
  const Error& error() const {
    SKYTRACK_CHECK(!ok(), "Result::error() of a result that holds a value");
    return std::get<1>(v_);
  }

 private:
  void check_value() const { SKYTRACK_CHECK(ok(), "Result::value() of an error: " + std::get<1>(v_).describe()); }
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)
  [[nodiscard]] bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const {
    SKYTRACK_CHECK(!ok_, "Status::error() of a success");
    return error_;
  }

 private:
  Error error_{};
  bool ok_ = true;
};

using Status = Result<void>;

inline Status ok_status() { return {}; }

// For a call that cannot fail by construction (the reason in `what`, e.g. "fHOG of the model patch, which
// holds at least one cell"): a failure is a broken invariant, so SKYTRACK_CHECK fails with the error.
template <class T>
void check_ok(const Result<T>& result, const char* what) {
  SKYTRACK_CHECK(result.ok(), std::string(what) + ": " + result.error().describe());
}

// For a call whose failure the caller handles by doing nothing: `why` says why that is correct (e.g.
// "a box without corners leaves the flow empty, which the consensus handles"). Prefer propagating.
template <class T>
void ignore_failure(const Result<T>& /*result*/, const char* /*why*/) {}

}  // namespace skytrack
