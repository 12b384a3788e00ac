#include "config/config_section.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "file_formats/number_text.hpp"

namespace config {

using file_formats::formatNumber;

// ---- Range ------------------------------------------------------------------------------------

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  if (std::isinf(v) && !infinite_allowed) return false;
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string("in ") + (lo_open ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo) return (lo_open ? "> " : ">= ") + formatNumber(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + formatNumber(hi);
  return "";
}

// ---- the YAML side ----------------------------------------------------------------------------

/// A bad key or value: the message, and where in the file it is.
struct ConfigError {
  YAML::Mark mark;
  std::string message;
};

struct ConfigSection::Impl {
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  /// What a node holds, for "got ..." in messages.
  static std::string describe(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Scalar:
        return '"' + node.Scalar() + '"';
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a map";
      default:
        return "nothing";
    }
  }

  [[noreturn]] static void fail(const YAML::Node& node, const std::string& path,
                                const std::string& what) {
    throw ConfigError{node.Mark(), path + ": " + what};
  }

  /// A plain (unquoted) scalar: quoted YAML scalars are strings, never numbers or booleans.
  static bool isPlainScalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

  static std::string_view withoutPlus(std::string_view s) {
    return (s.size() > 1 && s.front() == '+') ? s.substr(1) : s;
  }

  /// A YAML number (YAML 1.2 core schema: decimal or exponent, `.inf`, `-.inf`).
  static bool parseReal(const YAML::Node& node, double& value) {
    if (!isPlainScalar(node)) return false;
    const std::string& s = node.Scalar();
    for (const char* inf : {".inf", ".Inf", ".INF"}) {
      if (s == inf || s == std::string("+") + inf) return value = HUGE_VAL, true;
      if (s == std::string("-") + inf) return value = -HUGE_VAL, true;
    }
    return file_formats::parseNumber(withoutPlus(s), value) && std::isfinite(value);
  }

  static double readReal(const Field& f, const YAML::Node& node, const std::string& path) {
    double v = 0.0;
    if (!parseReal(node, v)) fail(node, path, "expected a number, got " + describe(node));
    if (!f.range.contains(v)) {
      const std::string range = f.range.describe();
      fail(node, path,
           (range.empty() ? std::string("must be finite") : "must be " + range) + ", got " +
               node.Scalar());
    }
    return v;
  }

  template <typename Int>
  static Int readInteger(const Field& f, const YAML::Node& node, const std::string& path,
                         const char* expected) {
    Int v = 0;
    if (!isPlainScalar(node) || !file_formats::parseNumber(withoutPlus(node.Scalar()), v)) {
      fail(node, path, std::string("expected ") + expected + ", got " + describe(node));
    }
    if (!f.range.contains(static_cast<double>(v))) {
      fail(node, path, "must be " + f.range.describe() + ", got " + node.Scalar());
    }
    return v;
  }

  static Value read(const Field& f, const YAML::Node& node, const std::string& path) {
    switch (f.kind) {
      case Kind::Real:
        return readReal(f, node, path);
      case Kind::Integer:
        return readInteger<std::int64_t>(f, node, path, "an integer");
      case Kind::Unsigned:
        return readInteger<std::uint64_t>(f, node, path, "a non-negative integer");
      case Kind::Boolean: {
        bool b = false;
        if (!isPlainScalar(node) || !YAML::convert<bool>::decode(node, b)) {
          fail(node, path, "expected true or false, got " + describe(node));
        }
        return b;
      }
      case Kind::Text:
        if (!node.IsScalar()) fail(node, path, "expected text, got " + describe(node));
        return node.Scalar();
      case Kind::Choice:
        for (std::size_t i = 0; node.IsScalar() && i < f.choices.size(); ++i) {
          if (node.Scalar() == f.choices[i]) return Choice{i};
        }
        fail(node, path, "expected one of " + listed(f.choices) + ", got " + describe(node));
      case Kind::Vector: {
        if (!node.IsSequence() || node.size() != 3) {
          fail(node, path, "expected a list of 3 numbers [x, y, z], got " + describe(node));
        }
        std::array<double, 3> a{};
        for (std::size_t i = 0; i < 3; ++i) {
          a[i] = readReal(f, node[i], path + "[" + std::to_string(i) + "]");
        }
        return a;
      }
    }
    fail(node, path, "unhandled field kind");
  }

  static std::string listed(const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
  }

  /// What one load reads from and what it found on the way.
  struct Load {
    std::string source;                     ///< the file (or "<text>") for messages
    std::vector<std::string>& deprecations; ///< old key names met
  };

  /// A key of `section` as given, or the key an old name of it stands for (recorded as a
  /// deprecation, with where it was met).
  static std::string current(const ConfigSection& section, const YAML::Node& key_node, const std::string& path,
                             Load& load) {
    const std::string& key = key_node.Scalar();
    for (const auto& [old_key, new_key] : section.renames_) {
      if (key != old_key) continue;
      load.deprecations.push_back(load.source + ":" + std::to_string(key_node.Mark().line + 1) + ": " +
                                  join(path, old_key) + " is deprecated: use " + join(path, new_key));
      return new_key;
    }
    return key;
  }

  static void apply(ConfigSection& section, const YAML::Node& node, const std::string& path, Load& load) {
    if (node.IsNull()) return;  // an empty file or `section:` with nothing under it
    if (!node.IsMap()) {
      fail(node, path.empty() ? "top level" : path,
           "expected a map of settings, got " + describe(node));
    }
    std::map<std::string, std::string> seen;  ///< key -> the name it was given by
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(kv.first, path, "keys must be names");
      const std::string key = current(section, kv.first, path, load);
      const std::string full = join(path, key);
      const auto [earlier, first] = seen.emplace(key, kv.first.Scalar());
      if (!first) {
        fail(kv.first, full, earlier->second == kv.first.Scalar()
                                 ? "given twice"
                                 : "given twice (as " + earlier->second + " and " + kv.first.Scalar() + ")");
      }
      Field* field = section.find(key);
      if (field == nullptr) {
        std::vector<std::string> known;
        for (const Field& f : section.fields_) known.push_back(f.key);
        fail(kv.first, full, "unknown key (known here: " + listed(known) + ")");
      }
      if (field->section) {
        apply(*field->section, kv.second, full, load);
      } else if (field->nullable && kv.second.IsNull()) {
        field->set(std::monostate{});
      } else if (!field->set(read(*field, kv.second, full))) {
        const std::string what =
            kv.second.IsScalar() ? "value " + kv.second.Scalar() : std::string("a component");
        fail(kv.second, full, what + " does not fit the field's type");
      }
    }
    for (const auto& rule : section.checks_) {
      try {
        rule();
      } catch (const std::invalid_argument& e) {
        fail(node, path.empty() ? "top level" : path, e.what());
      }
    }
  }

  // ---- dump -----------------------------------------------------------------------------------

  static std::string text(const Field& f, double v) {
    if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
    return f.single_precision ? file_formats::formatNumber(static_cast<float>(v)) : formatNumber(v);
  }

  static std::string text(const Field& f, const std::string& path) {
    const Value v = f.get();
    if (std::holds_alternative<std::monostate>(v)) return "~";
    switch (f.kind) {
      case Kind::Real:
        return text(f, std::get<double>(v));
      case Kind::Integer:
        return std::to_string(std::get<std::int64_t>(v));
      case Kind::Unsigned:
        return std::to_string(std::get<std::uint64_t>(v));
      case Kind::Boolean:
        return std::get<bool>(v) ? "true" : "false";
      case Kind::Text: {
        YAML::Emitter e;
        e << YAML::DoubleQuoted << std::get<std::string>(v);
        return e.c_str();
      }
      case Kind::Choice: {
        const std::size_t i = std::get<Choice>(v).index;
        if (i >= f.choices.size()) {
          throw std::logic_error("config " + path + ": current value has no registered name");
        }
        return f.choices[i];
      }
      case Kind::Vector: {
        const auto& a = std::get<std::array<double, 3>>(v);
        return "[" + text(f, a[0]) + ", " + text(f, a[1]) + ", " + text(f, a[2]) + "]";
      }
    }
    return "";
  }

  static std::string comment(const Field& f) {
    std::string c = f.doc;
    if (!f.unit.empty()) c += " [" + f.unit + "]";
    const std::string range = f.range.describe();
    if (!range.empty()) c += ", " + range;
    if (f.kind == Kind::Choice) c += "; one of: " + listed(f.choices);
    if (f.nullable) c += "; ~ = none";
    return c;
  }

  static void dump(const ConfigSection& section, const std::string& path, int depth,
                   std::string& out) {
    const std::string indent(2 * depth, ' ');
    for (const Field& f : section.fields_) {
      const std::string full = join(path, f.key);
      if (f.section) {
        if (depth == 0 && !out.empty()) out += "\n";  // top-level sections stand apart
        if (!f.section->doc_.empty()) out += indent + "# " + f.section->doc_ + "\n";
        out += indent + f.key + ":\n";
        dump(*f.section, full, depth + 1, out);
      } else {
        out += indent + "# " + comment(f) + "\n" + indent + f.key + ": " + text(f, full) + "\n";
      }
    }
  }

  static void collectKeys(const ConfigSection& section, const std::string& path,
                          std::vector<std::string>& keys) {
    for (const Field& f : section.fields_) {
      if (f.section) {
        collectKeys(*f.section, join(path, f.key), keys);
      } else {
        keys.push_back(join(path, f.key));
      }
    }
  }
};

// ---- ConfigSection ----------------------------------------------------------------------------

ConfigSection::ConfigSection(std::string doc) : doc_(std::move(doc)) {}
ConfigSection::ConfigSection(ConfigSection&&) noexcept = default;
ConfigSection& ConfigSection::operator=(ConfigSection&&) noexcept = default;
ConfigSection::~ConfigSection() = default;

ConfigSection::Field* ConfigSection::find(const std::string& key) {
  for (Field& f : fields_) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

ConfigSection& ConfigSection::addField(Field field) {
  // Registration mistakes are the programmer's: every key named once and documented.
  if (field.key.empty() || field.key.find('.') != std::string::npos) {
    throw std::logic_error("config key \"" + field.key +
                           "\" must be a non-empty name without dots");
  }
  if (find(field.key) != nullptr)
    throw std::logic_error("config key " + field.key + " registered twice");
  if (field.doc.empty())
    throw std::logic_error("config key " + field.key + " has no documentation");
  fields_.push_back(std::move(field));
  return *this;
}

ConfigSection& ConfigSection::section(std::string key, std::string doc) {
  Field f;
  f.key = std::move(key);
  f.doc = doc;
  f.section = std::make_unique<ConfigSection>(std::move(doc));
  ConfigSection& child = *f.section;
  addField(std::move(f));
  return child;
}

ConfigSection& ConfigSection::renamed(std::string old_key, std::string new_key) {
  if (find(new_key) == nullptr) throw std::logic_error("config: " + old_key + " renamed to unregistered " + new_key);
  if (find(old_key) != nullptr) throw std::logic_error("config: old name " + old_key + " is a key too");
  renames_.emplace_back(std::move(old_key), std::move(new_key));
  return *this;
}

ConfigSection& ConfigSection::check(std::function<void()> rule) {
  checks_.push_back(std::move(rule));
  return *this;
}

void ConfigSection::loadText(std::string_view yaml, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(std::string(source) + ":" + std::to_string(e.mark.line + 1) +
                             ": not valid YAML: " + e.msg);
  }
  deprecations_.clear();
  Impl::Load load{std::string(source), deprecations_};
  try {
    Impl::apply(*this, root, "", load);
  } catch (const ConfigError& e) {
    const std::string where = e.mark.is_null()
                                  ? std::string(source)
                                  : std::string(source) + ":" + std::to_string(e.mark.line + 1);
    throw std::invalid_argument(where + ": " + e.message);
  }
  for (const std::string& warning : deprecations_) spdlog::warn("{}", warning);
}

void ConfigSection::loadFile(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw std::runtime_error("cannot read configuration file " + file.string() +
                             ": it is a folder");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read configuration file " + file.string());
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read configuration file " + file.string());
  loadText(text.str(), file.string());
}

std::string ConfigSection::dump(std::string_view header) const {
  std::string out;
  std::istringstream lines{std::string(header)};
  for (std::string line; std::getline(lines, line);) out += "# " + line + "\n";
  Impl::dump(*this, "", 0, out);
  return out;
}

std::vector<std::string> ConfigSection::keys() const {
  std::vector<std::string> keys;
  Impl::collectKeys(*this, "", keys);
  return keys;
}

}  // namespace config
