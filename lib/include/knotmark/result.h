#pragma once
// One error type for the whole library, and Result<T> with std::expected's names, so that it can
// be swapped for std::expected once the project moves to C++23.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace knotmark {

/// Expected failures, as values. Broken invariants are assertions, not codes.
enum class Errc {
  invalid_argument,      ///< a caller passed a value outside the documented contract
  closed_direction,      ///< a non-affine map was asked for in a closed or periodic direction
  map_not_increasing,    ///< a rational-linear map that is not increasing on its domain
  pole_in_domain,        ///< a rational-linear map whose pole lies in the domain (paper eq. 7)
  offset_out_of_range,   ///< an offset outside [Dmin, Dmax] widened by half a bin
  degree_zero,           ///< a B-spline direction of degree 0
  too_few_knots,         ///< knots and multiplicities that cannot describe a B-spline
  not_mobius_image,      ///< a stego direction that no rational-linear map explains
  ambiguous_frame,       ///< a placement whose frame is degenerate or that a reader would rewrite
  not_placement_move,    ///< a suspect placement that no move of the cover's explains
  io_error,              ///< a file that cannot be read (or a folder that does not exist)
  write_failed,          ///< the output or the registry could not be written (disk full, permissions)
  parse_error,           ///< input that is not valid STEP (or not a valid key file, ...)
  no_shape,              ///< a readable file without any shape
  no_capacity,           ///< a model without eligible slots, or too few for the message
  message_too_long,      ///< a payload longer than the model can carry
  low_redundancy,        ///< the code would survive fewer losses than the caller's minimum
  no_valid_mark,         ///< nothing verifies under this key and cover
  verification_failed,   ///< the geometry differs from the original
  internal,              ///< an OCCT failure or a check of our own work that failed
};

const char* to_string(Errc code) noexcept;

struct Error {
  Errc code;
  std::string message;
};

/// The error side of a Result, as std::unexpected.
class Unexpected {
 public:
  explicit Unexpected(Error e) : error_(std::move(e)) {}
  Unexpected(Errc code, std::string message) : error_{code, std::move(message)} {}
  const Error& error() const& noexcept { return error_; }
  Error&& error() && noexcept { return std::move(error_); }

 private:
  Error error_;
};

inline Unexpected fail(Errc code, std::string message) { return Unexpected(code, std::move(message)); }

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit by design
  Result(Unexpected e) : state_(std::in_place_index<1>, std::move(e).error()) {}  // NOLINT

  bool has_value() const noexcept { return state_.index() == 0; }
  explicit operator bool() const noexcept { return has_value(); }

  T& value() & { assert(has_value()); return std::get<0>(state_); }
  const T& value() const& { assert(has_value()); return std::get<0>(state_); }
  T&& value() && { assert(has_value()); return std::get<0>(std::move(state_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  template <class U>
  T value_or(U&& fallback) const& { return has_value() ? value() : static_cast<T>(std::forward<U>(fallback)); }

  const Error& error() const& { assert(!has_value()); return std::get<1>(state_); }
  Error&& error() && { assert(!has_value()); return std::get<1>(std::move(state_)); }

 private:
  std::variant<T, Error> state_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Unexpected e) : error_(std::move(e).error()), failed_(true) {}  // NOLINT

  bool has_value() const noexcept { return !failed_; }
  explicit operator bool() const noexcept { return has_value(); }
  const Error& error() const& { assert(failed_); return error_; }

 private:
  Error error_{Errc::internal, {}};
  bool failed_ = false;
};

}  // namespace knotmark
