#pragma once
// The error tier below the boundary (core and control): a function that can
// refuse its input returns a Result<T> or a Status instead of throwing, so
// that the flight build compiles with -fno-exceptions -fno-rtti. The
// boundary (io, the CLI, Python, the C interface) turns a refusal into its
// own form: an exception with the file and key (simulation/checked.hpp), or
// a C status code. Messages are static strings: nothing here allocates.

#include <cassert>
#include <optional>
#include <type_traits>
#include <utility>

namespace keepout {

/// Why an input was refused.
enum class ErrorCode {
  InvalidArgument,   // a value outside the function's stated domain
  CapacityExceeded,  // a fixed-size container is full (kMaxCones, kMaxSensors, ...)
  Unsupported,       // a valid input that this part cannot take (say why in the message)
};

/// A refusal: its kind and a one-line reason that says what is allowed. The
/// message has static storage duration.
struct Error {
  ErrorCode code = ErrorCode::InvalidArgument;
  const char* message = "";
};

/// Success, or the Error that stopped it.
class [[nodiscard]] Status {
 public:
  constexpr Status() = default;
  // cppcheck-suppress noExplicitConstructor ; `return Error{...};` converts
  constexpr Status(Error e) : failed_(true), error_(e) {}  // NOLINT(google-explicit-constructor): return Error{...}
  static constexpr Status success() { return Status(); }

  constexpr bool ok() const { return !failed_; }
  constexpr explicit operator bool() const { return ok(); }
  /// The refusal. Domain: !ok().
  constexpr const Error& error() const {
    assert(failed_);
    return error_;
  }

 private:
  bool failed_ = false;
  Error error_{};
};

/// A value of T, or the Error that prevented it.
template <typename T>
class [[nodiscard]] Result {
  static_assert(!std::is_reference_v<T>, "Result holds values");

 public:
  // cppcheck-suppress noExplicitConstructor ; `return value;` converts, as std::expected's does
  Result(const T& v) : value_(v) {}           // NOLINT(google-explicit-constructor): return value;
  // cppcheck-suppress noExplicitConstructor ; as above
  Result(T&& v) : value_(std::move(v)) {}     // NOLINT(google-explicit-constructor)
  // cppcheck-suppress noExplicitConstructor ; `return Error{...};` converts
  Result(Error e) : error_(e) {}              // NOLINT(google-explicit-constructor): return Error{...};

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  /// The value. Domain: ok().
  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T& value() & {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  /// The refusal. Domain: !ok().
  const Error& error() const {
    assert(!ok());
    return error_;
  }
  /// The refusal as a Status (success when ok()).
  Status status() const { return ok() ? Status() : Status(error_); }

 private:
  std::optional<T> value_;
  Error error_{};
};

}  // namespace keepout
