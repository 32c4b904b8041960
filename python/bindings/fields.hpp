// Bindings made from the field lists (spidar/common/fields.hpp), so that a setting is declared
// once in C++ and its Python side follows:
// - every field a property whose docstring gives its unit, its doc and what it allows; the
//   setter takes exactly the field's type (no bool for a number, no float for an int, an int
//   the C++ type holds) and says which field refused what;
// - a keyword constructor (any field by name; an unknown name is refused with the fields listed);
// - a repr of the fields that differ from the defaults;
// - `fields()`, the names in order, and `schema()`, one dict per field: name, kind ("float",
//   "int", "bool", "enum", "str", "vector", "struct", "list", "optional_vector", "vectors",
//   "callable"), unit, doc, allowed (the range's text), range (lo, hi, lo_open, hi_open,
//   inf_ok; None when any value goes) and type (the Python class of a nested struct or of a
//   list's items). spidar.settings reads its key tree, types and ranges from it.
// Nested structs are returned by reference (sc.sim.dt = ... edits the scenario in place);
// everything else is returned as a copy. An object marked read-only (read_only(): a loop's
// settings and phases, which are copies) refuses every set with the way to change it, its
// nested structs are read-only too, its arrays are not writeable and its lists are tuples.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "spidar/common/fields.hpp"

namespace spidar::python {

namespace py = pybind11;

/// The Python class of a bound C++ type (a struct or an enum).
template <class M>
py::object python_type() {
  return py::type::of(py::cast(M{}));
}

template <class T>
struct is_std_function : std::false_type {};
template <class R, class... A>
struct is_std_function<std::function<R(A...)>> : std::true_type {};

template <class T>
struct is_std_vector : std::false_type {};
template <class T, class A>
struct is_std_vector<std::vector<T, A>> : std::true_type {};

/// A nested struct: a bound class (a settings struct, or one bound by hand), returned by
/// reference so that its fields can be set in place.
template <class M>
constexpr bool is_struct_field = is_settings<M> || (std::is_class_v<M> && !is_eigen_vector<M> &&
                                                    !std::is_same_v<M, std::string> && !is_std_vector<M>::value &&
                                                    !is_optional<M>::value && !is_std_function<M>::value);

/// The kind of a field's value, as schema() and the setters name it.
template <class M>
const char* field_kind() {
  if constexpr (is_struct_field<M>) return "struct";
  else if constexpr (is_settings_list<M>::value) return "list";
  else if constexpr (is_optional<M>::value) return "optional_vector";
  else if constexpr (is_vector_list<M>::value) return "vectors";
  else if constexpr (is_eigen_vector<M>) return "vector";
  else if constexpr (std::is_same_v<M, bool>) return "bool";
  else if constexpr (std::is_enum_v<M>) return "enum";
  else if constexpr (std::is_integral_v<M>) return "int";
  else if constexpr (std::is_floating_point_v<M>) return "float";
  else if constexpr (std::is_same_v<M, std::string>) return "str";
  else return "other";
}

/// The annotation of a field's value in the stubs.
template <class M>
std::string field_annotation() {
  if constexpr (is_struct_field<M> || std::is_enum_v<M>) return py::cast<std::string>(python_type<M>().attr("__qualname__"));
  else if constexpr (is_settings_list<M>::value)
    return "list[" + py::cast<std::string>(python_type<typename M::value_type>().attr("__qualname__")) + "]";
  else if constexpr (is_optional<M>::value) return "numpy.typing.ArrayLike | None";
  else if constexpr (is_vector_list<M>::value) return "list[numpy.typing.ArrayLike]";
  else if constexpr (is_eigen_vector<M>) return "numpy.typing.ArrayLike";
  else if constexpr (std::is_same_v<M, bool>) return "bool";
  else if constexpr (std::is_integral_v<M>) return "typing.SupportsInt";
  else if constexpr (std::is_floating_point_v<M>) return "typing.SupportsFloat";
  else if constexpr (std::is_same_v<M, std::string>) return "str";
  else return "typing.Any";
}

template <class M>
std::string getter_annotation() {
  if constexpr (is_eigen_vector<M>) return "numpy.ndarray";
  else if constexpr (is_optional<M>::value) return "numpy.ndarray | None";
  else if constexpr (is_vector_list<M>::value) return "list[numpy.ndarray]";
  else if constexpr (std::is_integral_v<M> && !std::is_same_v<M, bool>) return "int";
  else if constexpr (std::is_floating_point_v<M>) return "float";
  else return field_annotation<M>();
}

/// "must be a float (a number, not a bool)" and the like, for a refused value.
template <class M>
std::string expected_text() {
  if constexpr (std::is_same_v<M, bool>) return "a bool (True or False)";
  else if constexpr (std::is_integral_v<M>) {
    std::ostringstream os;
    os << "an int in [" << +std::numeric_limits<M>::min() << ", " << +std::numeric_limits<M>::max() << "]";
    return os.str();
  } else if constexpr (std::is_floating_point_v<M>) return "a float (a number, not a bool)";
  else if constexpr (std::is_same_v<M, std::string>) return "a string";
  else return std::string("a value of type ") + field_annotation<M>();
}

[[noreturn]] inline void refuse_value(const std::string& owner, const char* field, const py::handle& value,
                                      const std::string& expected) {
  std::ostringstream os;
  os << owner << "." << field << " = " << std::string(py::repr(value)) << " must be " << expected;
  throw ModelError(os.str());
}

// ---- Read-only copies ----

constexpr const char* kReadOnly = "_spidar_read_only";  // (path, how to change it) in the instance's __dict__

/// Marks a copy (of a class bound with py::dynamic_attr) read-only: `path` is how messages name it,
/// `how` says how to change what it is a copy of.
inline void read_only(const py::handle& obj, const std::string& path, const std::string& how) {
  py::getattr(obj, "__dict__")[kReadOnly] = py::make_tuple(path, how);
}

/// (path, how) of a read-only object, else None.
inline py::object read_only_mark(const py::handle& obj) {
  const py::object dict = py::getattr(obj, "__dict__", py::none());
  if (dict.is_none() || !dict.contains(kReadOnly)) return py::none();
  return dict[kReadOnly];
}

/// A value handed out by a read-only object: arrays not writeable, lists as tuples.
inline py::object read_only_value(py::object value) {
  if (py::isinstance<py::array>(value)) {
    value.attr("setflags")(py::arg("write") = false);
  } else if (py::isinstance<py::list>(value)) {
    py::list items = value;
    for (size_t i = 0; i < items.size(); ++i) items[i] = read_only_value(items[i]);
    return py::tuple(items);
  }
  return value;
}

[[noreturn]] inline void refuse_read_only(const py::object& mark, const char* field, const py::handle& value) {
  std::ostringstream os;
  os << py::cast<std::string>(mark[py::int_(0)]) << "." << field << " = " << std::string(py::repr(value))
     << " is not set: " << py::cast<std::string>(mark[py::int_(1)]);
  throw ModelError(os.str());
}

inline bool is_python_bool(const py::handle& v) {
  return PyBool_Check(v.ptr()) || py::isinstance(v, py::module_::import("numpy").attr("bool_"));
}

/// `value` as a field of type M, strictly (see the header comment); ModelError names the field.
template <class M>
M cast_field(const std::string& owner, const char* field, const py::handle& value) {
  if constexpr (std::is_same_v<M, bool>) {
    if (!is_python_bool(value)) refuse_value(owner, field, value, expected_text<M>());
    return PyObject_IsTrue(value.ptr()) == 1;
  } else if constexpr (std::is_integral_v<M>) {
    if (is_python_bool(value) || !PyIndex_Check(value.ptr())) refuse_value(owner, field, value, expected_text<M>());
    const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
    const py::int_ lo(std::numeric_limits<M>::min()), hi(std::numeric_limits<M>::max());
    if (i < lo || i > hi) refuse_value(owner, field, value, expected_text<M>());
    return py::cast<M>(i);
  } else if constexpr (std::is_floating_point_v<M>) {
    if (is_python_bool(value) || !(PyFloat_Check(value.ptr()) || PyIndex_Check(value.ptr()) ||
                                   py::isinstance(value, py::module_::import("numpy").attr("floating"))))
      refuse_value(owner, field, value, expected_text<M>());
    return static_cast<M>(PyFloat_AsDouble(value.ptr()));
  } else if constexpr (std::is_same_v<M, std::string>) {
    if (!py::isinstance<py::str>(value)) refuse_value(owner, field, value, expected_text<M>());
    return py::cast<std::string>(value);
  } else {
    try {
      return py::cast<M>(value);
    } catch (const py::cast_error&) {
      refuse_value(owner, field, value, expected_text<M>());
    }
  }
}

/// Whether two field values are equal (for the repr's "differs from the default").
template <class M>
bool field_equal(const M& a, const M& b) {
  if constexpr (is_struct_field<M> && !is_settings<M>) {
    return py::cast<std::string>(py::repr(py::cast(a))) == py::cast<std::string>(py::repr(py::cast(b)));
  } else if constexpr (is_settings<M>) {
    bool same = true;
    M::fields([&](auto member, const Field&) { same = same && field_equal(a.*member, b.*member); });
    return same;
  } else if constexpr (is_settings_list<M>::value || is_vector_list<M>::value) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
      if (!field_equal(a[i], b[i])) return false;
    return true;
  } else if constexpr (is_optional<M>::value) {
    return a.has_value() == b.has_value() && (!a || field_equal(*a, *b));
  } else if constexpr (is_eigen_vector<M>) {
    return a.size() == b.size() && a == b;
  } else if constexpr (is_std_function<M>::value) {
    return !a && !b;
  } else {
    return a == b;
  }
}

inline py::dict range_dict(const Range& r) {
  py::dict d;
  d["lo"] = r.lo;
  d["hi"] = r.hi;
  d["lo_open"] = r.lo_open;
  d["hi_open"] = r.hi_open;
  d["inf_ok"] = r.inf_ok;
  d["note"] = std::string(r.note);
  return d;
}

/// The properties, fields(), schema() and repr (unless with_repr is false) of settings struct T.
/// `name` is how messages name an object of T (its Python class name). `extra_names` are
/// fields bound by hand on `cls` (listed in fields() after T's own).
template <class T, class... Options>
void bind_fields(py::class_<T, Options...>& cls, const char* name, std::vector<std::string> extra_names = {},
                 bool with_repr = true) {
  const std::string owner = name;
  std::vector<std::string> names;
  py::list schema;
  py::options options;
  options.disable_function_signatures();  // the signatures below name each field's type
  T::fields([&](auto member, const Field& f) {
    using M = std::remove_reference_t<decltype(std::declval<T&>().*member)>;
    names.emplace_back(f.name);
    std::ostringstream doc;
    if (*f.unit) doc << "[" << f.unit << "] ";
    doc << f.doc;
    if (f.range.checked) doc << "; " << f.range.describe(std::is_integral_v<M> && !std::is_same_v<M, bool>);
    const std::string getter_doc = "(self: " + owner + ") -> " + getter_annotation<M>() + "\n\n" + doc.str();
    const std::string setter_doc = "(self: " + owner + ", arg0: " + field_annotation<M>() + ") -> None\n";
    py::cpp_function setter(
        [owner, key = std::string(f.name), member](const py::object& self, const py::object& value) {
          if (const py::object mark = read_only_mark(self); !mark.is_none()) refuse_read_only(mark, key.c_str(), value);
          self.cast<T&>().*member = cast_field<M>(owner, key.c_str(), value);
        },
        py::is_method(cls), py::doc(setter_doc.c_str()));
    if constexpr (is_struct_field<M>) {
      // By reference; the struct of a read-only object is read-only under its path.
      py::cpp_function getter(
          [member, key = std::string(f.name)](const py::object& self) {
            py::object out = py::cast(&(self.cast<T&>().*member), py::return_value_policy::reference_internal, self);
            if (const py::object mark = read_only_mark(self); !mark.is_none() && py::hasattr(out, "__dict__"))
              read_only(out, py::cast<std::string>(mark[py::int_(0)]) + "." + key, py::cast<std::string>(mark[py::int_(1)]));
            return out;
          },
          py::is_method(cls), py::doc(getter_doc.c_str()));
      cls.def_property(f.name, getter, setter);
    } else {
      py::cpp_function getter(
          [member](const py::object& self) {
            py::object out = py::cast(M(self.cast<const T&>().*member));
            return read_only_mark(self).is_none() ? out : read_only_value(out);
          },
          py::is_method(cls), py::doc(getter_doc.c_str()));
      cls.def_property(f.name, getter, setter);
    }
    py::dict entry;
    entry["name"] = f.name;
    entry["kind"] = field_kind<M>();
    entry["unit"] = f.unit;
    entry["doc"] = f.doc;
    entry["allowed"] = f.range.checked ? f.range.describe(std::is_integral_v<M>) : std::string("any value of its type");
    entry["range"] = f.range.checked ? py::object(range_dict(f.range)) : py::none();
    if constexpr (is_struct_field<M> || std::is_enum_v<M>) entry["type"] = python_type<M>();
    else if constexpr (is_settings_list<M>::value) entry["type"] = python_type<typename M::value_type>();
    else entry["type"] = py::none();
    schema.append(entry);
  });
  for (const std::string& extra : extra_names) names.push_back(extra);
  cls.def_static("fields", [names] { return names; }, "fields() -> list[str]\n\nthe fields' names, in order");
  cls.def_static("schema", [schema] { return schema; },
                 "schema() -> list[dict]\n\none dict per field: name, kind, unit, doc, allowed, range, type");
  if (!with_repr) return;
  cls.def("__repr__", [owner](const py::object& self) {
    const T& me = self.cast<const T&>();
    const T defaults{};
    std::ostringstream os;
    os << owner << "(";
    bool first = true;
    T::fields([&](auto member, const Field& f) {
      if (field_equal(me.*member, defaults.*member)) return;
      os << (first ? "" : ", ") << f.name << "=" << std::string(py::repr(self.attr(f.name)));
      first = false;
    });
    os << ")";
    return os.str();
  }, ("__repr__(self: spidar._core." + owner + ") -> str\n\nthe fields that differ from the defaults").c_str());
}

/// Read-only properties of a readings struct from its field list (names as Python sees them;
/// a quaternion as [x, y, z, w]), and fields().
template <class T, class... Options>
void bind_readings(py::class_<T, Options...>& cls) {
  std::vector<std::string> names;
  T::fields([&](auto member, const Field& f) {
    using M = std::remove_cv_t<std::remove_reference_t<decltype(std::declval<T&>().*member)>>;
    names.emplace_back(f.name);
    const std::string doc = std::string(*f.unit ? "[" + std::string(f.unit) + "] " : "") + f.doc;
    if constexpr (std::is_same_v<M, Eigen::Quaterniond>) {
      cls.def_property_readonly(
          f.name, [member](const T& s) { const auto& q = s.*member; return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()); },
          doc.c_str());
    } else {
      cls.def_property_readonly(f.name, [member](const T& s) { return M(s.*member); }, doc.c_str());
    }
  });
  cls.def_static("fields", [names] { return names; }, "the readings' names, in order");
}

/// Sets keyword arguments as fields of `self` (each must be one of `names`), through the
/// strict setters; an unknown name is refused with the fields listed.
inline void set_keywords(const py::object& self, const py::kwargs& kwargs, const std::string& owner,
                         const std::vector<std::string>& names) {
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      std::ostringstream os;
      os << owner << " has no field '" << key << "'; its fields:";
      for (const std::string& n : names) os << " " << n;
      throw ModelError(os.str());
    }
    py::setattr(self, key.c_str(), item.second);
  }
}

/// A keyword constructor for settings struct T: T(**kwargs), each keyword a field.
template <class T, class... Options>
void bind_keyword_init(py::class_<T, Options...>& cls, const char* name) {
  py::options options;
  options.disable_function_signatures();
  const std::string owner = name;
  cls.def(py::init([owner](const py::kwargs& kwargs) {
            auto self = py::cast(T());
            set_keywords(self, kwargs, owner, self.attr("fields")().template cast<std::vector<std::string>>());
            return self.template cast<T>();
          }),
          ("__init__(self: spidar._core." + owner + ", **kwargs) -> None\n\nThe defaults, each keyword (a field's name) set.")
              .c_str());
}

}  // namespace spidar::python

namespace spidar::python {

/// A settings class in one call: bind_fields and the keyword constructor.
template <class T, class... Options>
void bind_settings(py::class_<T, Options...>& cls, const char* name) {
  bind_fields(cls, name);
  bind_keyword_init(cls, name);
}

/// A settings class bound under `name`: the class, its fields and the keyword constructor.
template <class T, class... Extra>
py::class_<T> settings_class(py::handle scope, const char* name, const char* doc, const Extra&... extra) {
  py::class_<T> cls(scope, name, doc, extra...);
  bind_settings(cls, name);
  return cls;
}

}  // namespace spidar::python
