// Settings declared once. Every settings struct lists its fields in one static function,
//
//     template <class V> static void fields(V&& v) {
//       v(&SimulationConfig::dt, {"dt", "s", "> 0", "physics step"});
//       v(&SimulationConfig::joint_servo, {"joint_servo", "", "any", "leg-joint servo"});
//     }
//
// and everything else walks that list: the validation here (the first value outside its
// range throws ModelError naming the dotted key the user writes, "sim.joint_servo.backlash",
// its value and what is allowed), the Python bindings (properties with their docstrings,
// keyword constructors, reprs, the schema spidar.config reads its key tree and types from, the
// stubs generated from them) and the range tests. A field whose type has fields() of its own is
// a nested table (its keys are "name.field"); a std::vector of such structs is a list of tables.
// Relations between fields (one bounded by another, a value needed only when a switch is on)
// are a struct's `check_relations(prefix)`, called after its fields' ranges.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "spidar/model/robot_description.hpp"  // ModelError

namespace spidar {

/// The values a number, or each component of a vector, may take.
struct Range {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  Range() = default;
  /// A range as written in a field list: "any", "finite", "> 0", ">= 1", "< 2", "<= 2",
  /// "[0, 0.5]", "(0, 885]", "[0, 1)", "(0, 1)", each optionally followed by " or inf" (+inf
  /// allowed) and by "; note" (what a special value means: "0: no limit"). A malformed spec
  /// is a programming error: std::logic_error naming it.
  Range(const char* spec);  // NOLINT: implicit, so that a field's range is written as text
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  bool checked = true;    ///< false: any value of the type (bools, enums, names)
  bool inf_ok = false;    ///< +inf is allowed (it means "forever"; `note` says so)
  const char* note = "";  ///< what a special value means, e.g. "0: no limit"

  bool contains(double v) const {
    if (!checked) return true;
    if (std::isnan(v)) return false;
    if (std::isinf(v)) return inf_ok && v > 0.0;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  /// "> 0 and finite", "in [0, 0.5]", ">= 1 (0: none)", ...
  std::string describe(bool integer = false) const {
    std::ostringstream os;
    const bool low = std::isfinite(lo), high = std::isfinite(hi);
    if (!checked) {
      os << "any value";
    } else if (low && high) {
      os << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    } else if (low) {
      os << (lo_open ? "> " : ">= ") << lo << (integer || inf_ok ? "" : " and finite");
    } else if (high) {
      os << (hi_open ? "< " : "<= ") << hi << (integer ? "" : " and finite");
    } else {
      os << (integer ? "any integer" : "finite");
    }
    if (inf_ok) os << " (inf: without end)";
    if (*note) os << " (" << note << ")";
    return os.str();
  }
  Range with_inf() const {
    Range r = *this;
    r.inf_ok = true;
    return r;
  }
  Range noting(const char* text) const {
    Range r = *this;
    r.note = text;
    return r;
  }
};

inline Range any() {
  Range r;
  r.checked = false;
  return r;
}
inline Range finite() { return Range(); }
inline Range at_least(double lo) {
  Range r;
  r.lo = lo;
  return r;
}
inline Range positive() {
  Range r = at_least(0.0);
  r.lo_open = true;
  return r;
}
inline Range non_negative() { return at_least(0.0); }
inline Range closed(double lo, double hi) {
  Range r = at_least(lo);
  r.hi = hi;
  return r;
}
/// (lo, hi]
inline Range open_low(double lo, double hi) {
  Range r = closed(lo, hi);
  r.lo_open = true;
  return r;
}
/// [lo, hi)
inline Range open_high(double lo, double hi) {
  Range r = closed(lo, hi);
  r.hi_open = true;
  return r;
}

namespace detail {
[[noreturn]] inline void bad_range(const char* spec) {
  throw std::logic_error(std::string("malformed range '") + spec + "' in a field list");
}
inline double range_number(const std::string& text, const char* spec) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    bad_range(spec);
  }
  if (text.find_first_not_of(' ', used) != std::string::npos) bad_range(spec);
  return v;
}
}  // namespace detail

inline Range::Range(const char* spec) {
  std::string text = spec;
  if (const auto semi = text.find("; "); semi != std::string::npos) {
    note = spec + semi + 2;  // the literal outlives the field list
    text = text.substr(0, semi);
  }
  if (text.size() > 7 && text.compare(text.size() - 7, 7, " or inf") == 0) {
    inf_ok = true;
    text = text.substr(0, text.size() - 7);
  }
  if (text == "any") {
    checked = false;
  } else if (text == "finite") {
  } else if (text.rfind(">= ", 0) == 0) {
    lo = detail::range_number(text.substr(3), spec);
  } else if (text.rfind("> ", 0) == 0) {
    lo = detail::range_number(text.substr(2), spec);
    lo_open = true;
  } else if (text.rfind("<= ", 0) == 0) {
    hi = detail::range_number(text.substr(3), spec);
  } else if (text.rfind("< ", 0) == 0) {
    hi = detail::range_number(text.substr(2), spec);
    hi_open = true;
  } else if (text.size() > 4 && (text.front() == '[' || text.front() == '(') &&
             (text.back() == ']' || text.back() == ')') && text.find(", ") != std::string::npos) {
    const auto comma = text.find(", ");
    lo = detail::range_number(text.substr(1, comma - 1), spec);
    hi = detail::range_number(text.substr(comma + 2, text.size() - comma - 3), spec);
    lo_open = text.front() == '(';
    hi_open = text.back() == ')';
  } else {
    detail::bad_range(spec);
  }
}

/// One field of a settings struct: its key, its SI unit ("" for none), what it may be, and a
/// one-line description.
struct Field {
  const char* name;
  const char* unit;
  Range range;
  const char* doc;
};

// ---- What kind of value a field holds ----

// A generic lambda stands in for every visitor: detect fields() by calling it with one.
namespace detail {
struct ProbeVisitor {
  template <class M, class C>
  void operator()(M C::*, const Field&) const {}
};
template <class T, class = void>
struct has_fields_impl : std::false_type {};
template <class T>
struct has_fields_impl<T, std::void_t<decltype(T::fields(std::declval<ProbeVisitor&>()))>> : std::true_type {};
template <class T, class = void>
struct has_relations : std::false_type {};
template <class T>
struct has_relations<T, std::void_t<decltype(std::declval<const T&>().check_relations(std::string()))>>
    : std::true_type {};
}  // namespace detail

/// True for a settings struct (a type with its own fields()).
template <class T>
constexpr bool is_settings = detail::has_fields_impl<T>::value;

template <class T>
struct is_settings_list : std::false_type {};
template <class T>
struct is_settings_list<std::vector<T>> : std::bool_constant<is_settings<T>> {};

template <class T>
constexpr bool is_eigen_vector = std::is_base_of_v<Eigen::MatrixBase<T>, T>;

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

template <class T>
struct is_vector_list : std::false_type {};
template <class T, class A>
struct is_vector_list<std::vector<T, A>> : std::bool_constant<is_eigen_vector<T>> {};

// ---- Validation ----

/// The text of a value in a message: numbers as C++ streams them, vectors as "[a b c]".
template <class T>
std::string value_text(const T& value) {
  std::ostringstream os;
  if constexpr (is_eigen_vector<T>) {
    os << "[";
    for (Eigen::Index i = 0; i < value.size(); ++i) os << (i ? " " : "") << value[i];
    os << "]";
  } else {
    os << value;
  }
  return os.str();
}

/// Throws the message every refused setting gets: "sim.dt = -1 s must be > 0 and finite".
template <class T>
[[noreturn]] void refuse_field(const std::string& key, const T& value, const char* unit, const std::string& allowed) {
  std::ostringstream os;
  os << key << " = " << value_text(value) << (*unit ? " " : "") << unit << " must be " << allowed;
  throw ModelError(os.str());
}

template <class T>
void validate_fields(const T& settings, const std::string& prefix = "");

/// Checks one value against its field's range (nested settings and lists recursively).
template <class M>
void validate_value(const M& value, const std::string& key, const Field& f) {
  if constexpr (is_settings<M>) {
    validate_fields(value, key + ".");
  } else if constexpr (is_settings_list<M>::value) {
    for (size_t i = 0; i < value.size(); ++i) validate_fields(value[i], key + "[" + std::to_string(i) + "].");
  } else if constexpr (is_eigen_vector<M>) {
    for (Eigen::Index i = 0; i < value.size(); ++i)
      if (!f.range.contains(value[i])) refuse_field(key, value, f.unit, f.range.describe() + " (each component)");
  } else if constexpr (is_optional<M>::value) {
    if (value) validate_value(*value, key, f);
  } else if constexpr (is_vector_list<M>::value) {
    for (size_t i = 0; i < value.size(); ++i) validate_value(value[i], key + "[" + std::to_string(i) + "]", f);
  } else if constexpr (std::is_same_v<M, bool> || std::is_enum_v<M>) {
    // Any value of its type.
  } else if constexpr (std::is_integral_v<M>) {
    if (!f.range.contains(static_cast<double>(value))) refuse_field(key, value, f.unit, f.range.describe(true));
  } else if constexpr (std::is_floating_point_v<M>) {
    if (!f.range.contains(value)) refuse_field(key, value, f.unit, f.range.describe());
  }
  // Anything else (names, callables) is checked by its owner.
}

/// Every field of `settings` inside its range, then the struct's relations; throws ModelError
/// naming the key as prefix + field name (prefix "sim." for the simulation of a Scenario).
template <class T>
void validate_fields(const T& settings, const std::string& prefix) {
  T::fields([&](auto member, const Field& f) { validate_value(settings.*member, prefix + f.name, f); });
  if constexpr (detail::has_relations<T>::value) settings.check_relations(prefix);
}

}  // namespace spidar
