// SPDX-License-Identifier: Apache-2.0
// Loading (toml++) and printing of the Config declared by describe().
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "app/config.hpp"

namespace followd::app {
namespace {

std::string join_key(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : fmt::format("{}.{}", prefix, key);
}

std::string format_real(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, end);
  // TOML needs a '.' or exponent to read the value back as a float.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

// ---------------------------------------------------------------- loading --

/// Keys that were removed because another key owns the setting: the error
/// says where it is now.
const std::map<std::string, std::string, std::less<>> kMovedKeys{
    {"servo.search_timeout_s", "unknown key: the search time-out is guider.search_timeout_s"},
    {"redetect.rules.search_timeout_s", "unknown key: the search time-out is guider.search_timeout_s"},
    {"servo.rate_hz",
     "unknown key: the servo loop rate is rate_hz of the fl-servo row in [[daemon.threads]]"},
};

class TomlLoader final : public core::FieldVisitor {
 public:
  TomlLoader(const toml::table& table, std::string prefix, const std::string& origin,
             std::vector<std::string>& problems)
      : table_(table), prefix_(std::move(prefix)), origin_(origin), problems_(problems) {}

  /// Reports every key of this table that no field consumed.
  void finish() {
    for (auto&& [k, node] : table_) {
      if (seen_.contains(std::string(k.str()))) continue;
      const std::string path = join_key(prefix_, k.str());
      const auto moved = kMovedKeys.find(path);
      fail(node, path, moved == kMovedKeys.end() ? std::string("unknown key") : moved->second);
    }
  }

  void real(std::string_view key, double& value, core::Range<double> range, std::string_view unit,
            std::string_view) override {
    const toml::node* n = take(key);
    if (!n) return;
    double v = 0.0;
    if (auto f = n->as_floating_point()) {
      v = f->get();
    } else if (auto i = n->as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      return fail(*n, key, fmt::format("expected a number ({}), got {}", unit, type_name(*n)));
    }
    if (!std::isfinite(v) || v < range.min || v > range.max)
      return fail(*n, key,
                  fmt::format("value {} out of range [{}, {}] {}", format_real(v), format_real(range.min),
                              format_real(range.max), unit));
    value = v;
  }

  void integer(std::string_view key, std::int64_t& value, core::Range<std::int64_t> range,
               std::string_view unit, std::string_view) override {
    const toml::node* n = take(key);
    if (!n) return;
    auto i = n->as_integer();
    if (!i) return fail(*n, key, fmt::format("expected an integer ({}), got {}", unit, type_name(*n)));
    if (i->get() < range.min || i->get() > range.max)
      return fail(*n, key,
                  fmt::format("value {} out of range [{}, {}] {}", i->get(), range.min, range.max, unit));
    value = i->get();
  }

  void boolean(std::string_view key, bool& value, std::string_view) override {
    const toml::node* n = take(key);
    if (!n) return;
    auto b = n->as_boolean();
    if (!b) return fail(*n, key, fmt::format("expected true or false, got {}", type_name(*n)));
    value = b->get();
  }

  void text(std::string_view key, std::string& value, std::string_view, bool required) override {
    const toml::node* n = take(key);
    if (!n) return;
    auto s = n->as_string();
    if (!s) return fail(*n, key, fmt::format("expected a string, got {}", type_name(*n)));
    if (required && s->get().empty()) return fail(*n, key, "must not be empty");
    value = s->get();
  }

  void choice(std::string_view key, std::string& value, std::initializer_list<std::string_view> choices,
              std::string_view) override {
    const toml::node* n = take(key);
    if (!n) return;
    auto s = n->as_string();
    std::string allowed;
    for (auto c : choices) {
      if (!allowed.empty()) allowed += ", ";
      allowed += quote(c);
    }
    if (!s) return fail(*n, key, fmt::format("expected one of {}, got {}", allowed, type_name(*n)));
    for (auto c : choices)
      if (s->get() == c) {
        value = s->get();
        return;
      }
    fail(*n, key, fmt::format("{} is not one of {}", quote(s->get()), allowed));
  }

  void reals(std::string_view key, std::vector<double>& values, core::Range<double> range,
             core::Range<std::size_t> count, std::string_view unit, std::string_view) override {
    const toml::node* n = take(key);
    if (!n) return;
    auto arr = n->as_array();
    if (!arr) return fail(*n, key, fmt::format("expected an array of numbers ({})", unit));
    if (arr->size() < count.min || arr->size() > count.max)
      return fail(*n, key,
                  fmt::format("expected {} to {} values, got {}", count.min, count.max, arr->size()));
    std::vector<double> out;
    for (auto&& el : *arr) {
      double v = 0.0;
      if (auto f = el.as_floating_point())
        v = f->get();
      else if (auto i = el.as_integer())
        v = static_cast<double>(i->get());
      else
        return fail(el, key, fmt::format("array element is {}, expected a number", type_name(el)));
      if (!std::isfinite(v) || v < range.min || v > range.max)
        return fail(el, key,
                    fmt::format("element {} out of range [{}, {}] {}", format_real(v), format_real(range.min),
                                format_real(range.max), unit));
      out.push_back(v);
    }
    values = std::move(out);
  }

  void table(std::string_view key, std::string_view,
             const std::function<void(FieldVisitor&)>& body) override {
    const toml::node* n = take(key);
    if (!n) {
      // Absent table: still run the body on an empty table so constraints
      // between defaults are checked.
      static const toml::table empty;
      TomlLoader sub(empty, join_key(prefix_, key), origin_, problems_);
      body(sub);
      return;
    }
    auto t = n->as_table();
    if (!t) return fail(*n, key, fmt::format("expected a table, got {}", type_name(*n)));
    TomlLoader sub(*t, join_key(prefix_, key), origin_, problems_);
    body(sub);
    sub.finish();
  }

  void table_list(std::string_view key, std::string_view, std::size_t,
                  const std::function<void(std::size_t)>& resize,
                  const std::function<void(std::size_t, FieldVisitor&)>& body) override {
    const toml::node* n = take(key);
    if (!n) return;
    auto arr = n->as_array();
    if (!arr || !arr->is_array_of_tables())
      return fail(*n, key, "expected an array of tables ([[" + join_key(prefix_, key) + "]])");
    resize(arr->size());
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table* element = arr->get_as<toml::table>(i);
      if (element == nullptr) return fail(*n, key, "array element is not a table");
      TomlLoader sub(*element, fmt::format("{}[{}]", join_key(prefix_, key), i), origin_, problems_);
      body(i, sub);
      sub.finish();
    }
  }

  void check(bool ok, std::string_view key, std::string_view message) override {
    if (ok) return;
    if (const toml::node* n = table_.get(key)) return fail(*n, key, message);
    problems_.push_back(fmt::format("{}: key '{}': {}", origin_, join_key(prefix_, key), message));
  }

 private:
  const toml::node* take(std::string_view key) {
    seen_.insert(std::string(key));
    return table_.get(key);
  }

  static std::string_view type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string:
        return "a string";
      case toml::node_type::integer:
        return "an integer";
      case toml::node_type::floating_point:
        return "a float";
      case toml::node_type::boolean:
        return "a boolean";
      case toml::node_type::table:
        return "a table";
      case toml::node_type::array:
        return "an array";
      default:
        return "a date/time";
    }
  }

  void fail(const toml::node& n, std::string_view key, std::string_view message) {
    const auto& src = n.source();
    const std::string full = key.find('.') == std::string_view::npos && !key.starts_with(prefix_)
                                 ? join_key(prefix_, key)
                                 : std::string(key);
    problems_.push_back(
        fmt::format("{}:{}:{}: key '{}': {}", origin_, src.begin.line, src.begin.column, full, message));
  }

  const toml::table& table_;
  std::string prefix_;
  const std::string& origin_;
  std::vector<std::string>& problems_;
  std::set<std::string> seen_;
};

// --------------------------------------------------------------- printing --

/// Collects "path -> formatted value" so the printer can show defaults.
class ValueRecorder final : public core::FieldVisitor {
 public:
  explicit ValueRecorder(std::map<std::string, std::string>& out, std::string prefix = {})
      : out_(out), prefix_(std::move(prefix)) {}
  void real(std::string_view k, double& v, core::Range<double>, std::string_view, std::string_view) override {
    put(k, format_real(v));
  }
  void integer(std::string_view k, std::int64_t& v, core::Range<std::int64_t>, std::string_view,
               std::string_view) override {
    put(k, std::to_string(v));
  }
  void boolean(std::string_view k, bool& v, std::string_view) override { put(k, v ? "true" : "false"); }
  void text(std::string_view k, std::string& v, std::string_view, bool) override { put(k, quote(v)); }
  void choice(std::string_view k, std::string& v, std::initializer_list<std::string_view>,
              std::string_view) override {
    put(k, quote(v));
  }
  void reals(std::string_view k, std::vector<double>& v, core::Range<double>, core::Range<std::size_t>,
             std::string_view, std::string_view) override {
    put(k, format_list(v));
  }
  void table(std::string_view k, std::string_view, const std::function<void(FieldVisitor&)>& body) override {
    ValueRecorder sub(out_, join_key(prefix_, k));
    body(sub);
  }
  void table_list(std::string_view k, std::string_view, std::size_t n,
                  const std::function<void(std::size_t)>&,
                  const std::function<void(std::size_t, FieldVisitor&)>& body) override {
    put(k, fmt::format("{} entries", n));
    for (std::size_t i = 0; i < n; ++i) {
      ValueRecorder sub(out_, fmt::format("{}[{}]", join_key(prefix_, k), i));
      body(i, sub);
    }
  }
  void check(bool, std::string_view, std::string_view) override {}

  static std::string format_list(const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + format_real(v[i]);
    return s + "]";
  }

 private:
  void put(std::string_view k, std::string v) { out_[join_key(prefix_, k)] = std::move(v); }
  std::map<std::string, std::string>& out_;
  std::string prefix_;
};

/// Writes TOML: scalar keys of a table first, then its sub-tables (TOML order).
class TomlPrinter final : public core::FieldVisitor {
 public:
  TomlPrinter(const std::map<std::string, std::string>& defaults, std::string header, std::string prefix)
      : defaults_(defaults), header_(std::move(header)), prefix_(std::move(prefix)) {}

  [[nodiscard]] std::string render() const {
    std::string out;
    if (!header_.empty()) out += header_;
    out += body_;
    for (const auto& c : children_) out += "\n" + c;
    return out;
  }

  void real(std::string_view k, double& v, core::Range<double> r, std::string_view unit,
            std::string_view doc) override {
    emit(k, format_real(v), doc,
         fmt::format("{}, range [{}, {}]", unit, format_real(r.min), format_real(r.max)));
  }
  void integer(std::string_view k, std::int64_t& v, core::Range<std::int64_t> r, std::string_view unit,
               std::string_view doc) override {
    emit(k, std::to_string(v), doc, fmt::format("{}, range [{}, {}]", unit, r.min, r.max));
  }
  void boolean(std::string_view k, bool& v, std::string_view doc) override {
    emit(k, v ? "true" : "false", doc, "true|false");
  }
  void text(std::string_view k, std::string& v, std::string_view doc, bool required) override {
    emit(k, quote(v), doc, required ? "string, required" : "string");
  }
  void choice(std::string_view k, std::string& v, std::initializer_list<std::string_view> choices,
              std::string_view doc) override {
    std::string allowed;
    for (auto c : choices) {
      if (!allowed.empty()) allowed += '|';
      allowed += c;
    }
    emit(k, quote(v), doc, allowed);
  }
  void reals(std::string_view k, std::vector<double>& v, core::Range<double> r, core::Range<std::size_t> n,
             std::string_view unit, std::string_view doc) override {
    emit(k, ValueRecorder::format_list(v), doc,
         fmt::format("{} to {} values in {}, range [{}, {}]", n.min, n.max, unit, format_real(r.min),
                     format_real(r.max)));
  }
  void table(std::string_view k, std::string_view doc,
             const std::function<void(FieldVisitor&)>& body) override {
    const std::string path = join_key(prefix_, k);
    TomlPrinter sub(defaults_, fmt::format("# {}\n[{}]\n", doc, path), path);
    body(sub);
    children_.push_back(sub.render());
  }
  void table_list(std::string_view k, std::string_view doc, std::size_t n,
                  const std::function<void(std::size_t)>&,
                  const std::function<void(std::size_t, FieldVisitor&)>& body) override {
    const std::string path = join_key(prefix_, k);
    if (n == 0) children_.push_back(fmt::format("# {}\n# (no [[{}]] entries)\n", doc, path));
    for (std::size_t i = 0; i < n; ++i) {
      TomlPrinter sub(defaults_, fmt::format("# {}\n[[{}]]\n", doc, path), fmt::format("{}[{}]", path, i));
      body(i, sub);
      children_.push_back(sub.render());
    }
  }
  void check(bool, std::string_view, std::string_view) override {}

 private:
  void emit(std::string_view k, const std::string& value, std::string_view doc, const std::string& what) {
    const std::string path = join_key(prefix_, k);
    auto d = defaults_.find(path);
    std::string def = d == defaults_.end() ? "none" : d->second;
    body_ += fmt::format("# {} [{}] (default {})\n{} = {}\n", doc, what, def, k, value);
  }

  const std::map<std::string, std::string>& defaults_;
  std::string header_;
  std::string prefix_;
  std::string body_;
  std::vector<std::string> children_;
};

}  // namespace

void parse_fields(std::string_view text, const std::string& origin,
                  const std::function<void(core::FieldVisitor&)>& describe_root) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw ConfigError({fmt::format("{}:{}:{}: TOML syntax error: {}", origin, src.begin.line,
                                   src.begin.column, e.description())});
  }
  std::vector<std::string> problems;
  TomlLoader loader(root, "", origin, problems);
  describe_root(loader);
  loader.finish();
  if (!problems.empty()) throw ConfigError(std::move(problems));
}

void load_fields(const std::filesystem::path& path,
                 const std::function<void(core::FieldVisitor&)>& describe_root) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError({fmt::format("{}: cannot open file", path.string())});
  std::stringstream ss;
  ss << in.rdbuf();
  parse_fields(ss.str(), path.string(), describe_root);
}

Config parse_config(std::string_view text, const std::string& origin) {
  Config c;
  parse_fields(text, origin, [&](core::FieldVisitor& f) { describe(f, c); });
  return c;
}

Config load_config(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError({fmt::format("{}: cannot open configuration file", path.string())});
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path.string());
}

std::string print_config(const Config& c) {
  std::map<std::string, std::string> defaults;
  Config defaults_config;
  ValueRecorder recorder(defaults);
  describe(recorder, defaults_config);
  Config copy = c;  // describe() takes non-const references
  TomlPrinter printer(defaults, "", "");
  describe(printer, copy);
  return "# followd configuration. Every key: documentation [unit, range] (default).\n"
         "# Keys left out take their default; unknown keys are errors.\n\n" +
         printer.render();
}

}  // namespace followd::app
