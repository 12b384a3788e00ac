#pragma once
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

/// A binder between YAML configuration files and plain parameter structs.
///
/// Each struct's fields are registered once — key, the field itself, documentation, unit,
/// accepted range — into a ConfigSection; sections nest. From that one registration come
/// both the loader (which rejects unknown keys, wrong types and out-of-range values with the
/// key's full path, e.g. `planning.flight.vmax: expected a number, got "fast"`) and the
/// documented YAML of the current values (the defaults, for `--print-config`).
namespace config {

/// The values a number may take. Finite only, unless allowInfinite().
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  ///< lo itself excluded
  bool hi_open = false;  ///< hi itself excluded
  bool infinite_allowed = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, kInf, true, false}; }      ///< > 0
  static Range nonNegative() { return {0.0, kInf, false, false}; }  ///< >= 0
  static Range atLeast(double lo) { return {lo, kInf, false, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }  ///< [lo, hi]
  /// (lo, hi]
  static Range aboveUpTo(double lo, double hi) { return {lo, hi, true, false}; }
  /// The same range, and also -inf/+inf (YAML `.inf`, `-.inf`) where the bounds allow them.
  Range allowInfinite() const {
    Range r = *this;
    r.infinite_allowed = true;
    return r;
  }

  bool contains(double v) const;
  /// "> 0", "in [0, 1]", "" when unbounded.
  std::string describe() const;

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
};

class ConfigSection {
 public:
  /// `doc` heads the section in the dumped YAML.
  explicit ConfigSection(std::string doc = {});
  ConfigSection(ConfigSection&&) noexcept;
  ConfigSection& operator=(ConfigSection&&) noexcept;
  ~ConfigSection();

  /// Registers a field: a number (float, double, any integer type), bool, std::string or a
  /// 3-vector (Eigen::Vector3d/3f, `[x, y, z]`), or a std::optional of one, which YAML's null
  /// (`~`, or the key with no value) empties. `field` must outlive the section. `doc` is
  /// required; `unit` and `range` are shown in the dump and `range` is enforced on load
  /// (per component for vectors).
  template <typename T>
  ConfigSection& add(std::string key, T& field, std::string doc, std::string unit = {},
                     Range range = {});

  /// Registers an enum field spelled in YAML as one of `names`.
  template <typename E>
  ConfigSection& addChoice(std::string key, E& field, std::vector<std::pair<std::string, E>> names,
                           std::string doc);

  /// Registers a nested section under `key` and returns it, to register its fields.
  ConfigSection& section(std::string key, std::string doc);

  /// An old name of one of this section's keys (`new_key`, registered before): a file that
  /// still uses it loads as if it gave the new key, with a deprecation warning naming both
  /// (logged, and kept in deprecations()). Giving both names is an error.
  ConfigSection& renamed(std::string old_key, std::string new_key);

  /// A whole-section rule run after the section's keys are loaded (e.g. a struct's own
  /// validate(), or reserve < budget). It throws std::invalid_argument; the loader prefixes
  /// the message with the section's path.
  ConfigSection& check(std::function<void()> rule);

  /// Applies a YAML file onto the registered fields; absent keys keep their values. Throws
  /// std::runtime_error naming the file when it cannot be read or is not YAML, and
  /// std::invalid_argument "FILE:LINE: KEY.PATH: what is wrong" for a bad key or value.
  /// After an error some fields may hold loaded values: load into fresh structs and keep
  /// them only on success (as loadMissionConfig() does).
  void loadFile(const std::filesystem::path& file);
  /// The same for YAML text; `source` names it in messages.
  void loadText(std::string_view yaml, std::string_view source = "<text>");

  /// The registered fields' current values as documented YAML that loadText() accepts.
  std::string dump(std::string_view header = {}) const;

  /// Full dotted paths of every registered value (not of sections), in registration order.
  std::vector<std::string> keys() const;

  /// The deprecation warnings of the last load ("FILE:LINE: old.key is deprecated: use
  /// new.key"), in the order met.
  const std::vector<std::string>& deprecations() const { return deprecations_; }

  // ---- below: what the templates above build; not for direct use --------------------------
  struct Choice {
    std::size_t index;
  };
  /// std::monostate: an empty optional.
  using Value = std::variant<double, std::int64_t, std::uint64_t, bool, std::string, Choice,
                             std::array<double, 3>, std::monostate>;
  enum class Kind { Real, Integer, Unsigned, Boolean, Text, Choice, Vector };

 private:
  struct Field {
    std::string key, doc, unit;
    Kind kind = Kind::Real;
    Range range;
    bool single_precision = false;          ///< float storage: dumped with float digits
    bool nullable = false;                  ///< a std::optional: null empties it
    std::vector<std::string> choices;       ///< Kind::Choice
    std::function<bool(const Value&)> set;  ///< false: the value does not fit the C++ type
    std::function<Value()> get;
    std::unique_ptr<ConfigSection> section;  ///< set for a nested section instead of a value
  };

  ConfigSection& addField(Field field);
  Field* find(const std::string& key);
  template <typename T>
  struct IsOptional : std::false_type {};
  template <typename T>
  struct IsOptional<std::optional<T>> : std::true_type {};
  template <typename T>
  static constexpr bool isVector3() {
    if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
      return T::RowsAtCompileTime == 3 && T::ColsAtCompileTime == 1;
    } else {
      return false;
    }
  }

  struct Impl;  // the YAML side, in config.cpp
  friend struct Impl;

  std::string doc_;
  std::vector<Field> fields_;
  std::vector<std::pair<std::string, std::string>> renames_;  ///< (old key, new key)
  std::vector<std::function<void()>> checks_;
  std::vector<std::string> deprecations_;  ///< of the last load (kept by the top section)
};

// ---- template definitions ---------------------------------------------------------------------

template <typename T>
ConfigSection& ConfigSection::add(std::string key, T& field, std::string doc, std::string unit,
                                  Range range) {
  Field f;
  f.key = std::move(key);
  f.doc = std::move(doc);
  f.unit = std::move(unit);
  f.range = range;
  if constexpr (IsOptional<T>::value) {
    // The value's own field, bound to a scratch value that the optional is copied through.
    auto scratch = std::make_shared<typename T::value_type>();
    ConfigSection inner;
    inner.add(f.key, *scratch, f.doc, f.unit, range);
    Field& g = inner.fields_.back();
    f.kind = g.kind;
    f.single_precision = g.single_precision;
    f.nullable = true;
    f.set = [&field, scratch, set = std::move(g.set)](const Value& v) {
      if (std::holds_alternative<std::monostate>(v)) return field.reset(), true;
      if (!set(v)) return false;
      field = *scratch;
      return true;
    };
    f.get = [&field, scratch, get = std::move(g.get)]() -> Value {
      if (!field) return std::monostate{};
      *scratch = *field;
      return get();
    };
  } else if constexpr (std::is_same_v<T, bool>) {
    f.kind = Kind::Boolean;
    f.set = [&field](const Value& v) { return field = std::get<bool>(v), true; };
    f.get = [&field] { return Value(field); };
  } else if constexpr (std::is_floating_point_v<T>) {
    f.kind = Kind::Real;
    f.single_precision = std::is_same_v<T, float>;
    f.set = [&field](const Value& v) {
      const double d = std::get<double>(v);
      if (std::isfinite(d) && std::abs(d) > std::numeric_limits<T>::max()) return false;
      field = static_cast<T>(d);
      return true;
    };
    f.get = [&field] { return Value(static_cast<double>(field)); };
  } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    f.kind = Kind::Integer;
    f.set = [&field](const Value& v) {
      const std::int64_t i = std::get<std::int64_t>(v);
      if (i < std::numeric_limits<T>::min() || i > std::numeric_limits<T>::max()) return false;
      field = static_cast<T>(i);
      return true;
    };
    f.get = [&field] { return Value(static_cast<std::int64_t>(field)); };
  } else if constexpr (std::is_integral_v<T>) {
    f.kind = Kind::Unsigned;
    f.set = [&field](const Value& v) {
      const std::uint64_t u = std::get<std::uint64_t>(v);
      if (u > std::numeric_limits<T>::max()) return false;
      field = static_cast<T>(u);
      return true;
    };
    f.get = [&field] { return Value(static_cast<std::uint64_t>(field)); };
  } else if constexpr (std::is_same_v<T, std::string>) {
    f.kind = Kind::Text;
    f.set = [&field](const Value& v) { return field = std::get<std::string>(v), true; };
    f.get = [&field] { return Value(field); };
  } else if constexpr (isVector3<T>()) {
    using Scalar = typename T::Scalar;
    f.kind = Kind::Vector;
    f.single_precision = std::is_same_v<Scalar, float>;
    f.set = [&field](const Value& v) {
      const auto& a = std::get<std::array<double, 3>>(v);
      for (double d : a) {
        if (std::isfinite(d) && std::abs(d) > std::numeric_limits<Scalar>::max()) return false;
      }
      field = T(static_cast<Scalar>(a[0]), static_cast<Scalar>(a[1]), static_cast<Scalar>(a[2]));
      return true;
    };
    f.get = [&field] {
      return Value(std::array<double, 3>{static_cast<double>(field.x()),
                                         static_cast<double>(field.y()),
                                         static_cast<double>(field.z())});
    };
  } else {
    static_assert(!sizeof(T*),
                  "ConfigSection::add: unsupported field type (use addChoice for enums)");
  }
  return addField(std::move(f));
}

template <typename E>
ConfigSection& ConfigSection::addChoice(std::string key, E& field,
                                        std::vector<std::pair<std::string, E>> names,
                                        std::string doc) {
  static_assert(std::is_enum_v<E>, "addChoice is for enums");
  Field f;
  f.key = std::move(key);
  f.doc = std::move(doc);
  f.kind = Kind::Choice;
  std::vector<E> values;
  for (auto& [name, value] : names) {
    f.choices.push_back(name);
    values.push_back(value);
  }
  f.set = [&field, values](const Value& v) {
    field = values.at(std::get<Choice>(v).index);
    return true;
  };
  // A value missing from `names` gets an index past the end: dump() reports it.
  f.get = [&field, values] {
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (values[i] == field) return Value(Choice{i});
    }
    return Value(Choice{values.size()});
  };
  return addField(std::move(f));
}

}  // namespace config
