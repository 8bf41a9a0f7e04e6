// SPDX-License-Identifier: Apache-2.0
#pragma once
// Declarative description of a Params struct, written once per algorithm and
// used for loading, validating and printing configuration (src/app/config):
//
//   void describe(FieldVisitor& f, ServoParams& p) {
//     f.real("k1", p.k1, {0.0, 10.0}, "1/s", "proportional gain (eq. 35)");
//   }
//
// A loader visitor reads and range-checks values from a file, a printer
// visitor writes them back with their documentation. Defaults therefore live
// in exactly one place: the struct's member initialisers.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace followd::core {

template <class T>
struct Range {
  T min;
  T max;
};

class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;

  virtual void real(std::string_view key, double& value, Range<double> range, std::string_view unit,
                    std::string_view doc) = 0;
  virtual void integer(std::string_view key, std::int64_t& value, Range<std::int64_t> range,
                       std::string_view unit, std::string_view doc) = 0;
  virtual void boolean(std::string_view key, bool& value, std::string_view doc) = 0;
  /// Free text (paths, names). Empty strings are allowed unless `required`.
  virtual void text(std::string_view key, std::string& value, std::string_view doc,
                    bool required = false) = 0;
  /// One of a fixed set of words.
  virtual void choice(std::string_view key, std::string& value,
                      std::initializer_list<std::string_view> choices, std::string_view doc) = 0;
  /// A list of numbers, each in `range`, with a count in `count`.
  virtual void reals(std::string_view key, std::vector<double>& values, Range<double> range,
                     Range<std::size_t> count, std::string_view unit, std::string_view doc) = 0;
  /// A nested table `[parent.key]`.
  virtual void table(std::string_view key, std::string_view doc,
                     const std::function<void(FieldVisitor&)>& body) = 0;
  /// An array of tables `[[parent.key]]`: `resize` is called with the count
  /// found (loader) and `body` once per element.
  virtual void table_list(std::string_view key, std::string_view doc, std::size_t current_size,
                          const std::function<void(std::size_t)>& resize,
                          const std::function<void(std::size_t, FieldVisitor&)>& body) = 0;
  /// A constraint between fields; a loader reports `message` at `key` when
  /// `ok` is false. Printers ignore it.
  virtual void check(bool ok, std::string_view key, std::string_view message) = 0;

  // Typed conveniences so Params structs can use their natural types.
  template <class Int>
  requires(std::is_integral_v<Int> &&
           !std::is_same_v<Int, bool>) void integer(std::string_view key, Int& value,
                                                    Range<std::int64_t> range, std::string_view unit,
                                                    std::string_view doc) {
    auto wide = static_cast<std::int64_t>(value);
    integer(key, wide, range, unit, doc);
    value = static_cast<Int>(wide);
  }
  void real(std::string_view key, float& value, Range<double> range, std::string_view unit,
            std::string_view doc) {
    auto wide = static_cast<double>(value);
    real(key, wide, range, unit, doc);
    value = static_cast<float>(wide);
  }
  template <class T, class Fn>
  void list(std::string_view key, std::string_view doc, std::vector<T>& items, Fn&& describe_item) {
    table_list(
        key, doc, items.size(), [&](std::size_t n) { items.resize(n); },
        [&](std::size_t i, FieldVisitor& f) { describe_item(f, items[i]); });
  }
};

}  // namespace followd::core
