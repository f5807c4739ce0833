// Shared, typed arrays: the storage under every tsubu object.
//
// Copying an Array shares its elements (a shallow copy, like copying the object
// that holds it); clone() makes an independent deep copy. The elements are plain
// and editable through data()/span()/operator[]: an object's arrays are meant to
// be reached and changed by the user, and validate() checks them afterwards.
//
// Storage is a std::vector with DefaultInitAllocator: Array(n) and
// Array(n, fill) fill as before, Array(n, Uninitialized{}) leaves the elements
// for the caller to write (importers read straight into it), and large arrays
// sit on huge pages. Note that vector().resize(n) on that storage leaves new
// elements of scalar and GLM types uninitialised; use resize(n, T{}) for zeros.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <string_view>
#include <variant>
#include <vector>

#include "tsubu/core/default_init_allocator.hpp"

namespace tsubu {

// The vector under an Array.
template <class T>
using ArrayStorage = std::vector<T, DefaultInitAllocator<T>>;

template <class T>
class Array {
 public:
  using value_type = T;

  using Storage = ArrayStorage<T>;

  Array() = default;
  // n value-initialised (zero) elements.
  explicit Array(std::size_t n) : data_(std::make_shared<Storage>(n, T{})) {}
  // n elements left for the caller to overwrite before anything reads them.
  Array(std::size_t n, Uninitialized) : data_(std::make_shared<Storage>(n)) {}
  Array(std::size_t n, const T& fill) : data_(std::make_shared<Storage>(n, fill)) {}
  Array(std::initializer_list<T> values) : data_(std::make_shared<Storage>(values)) {}
  // Takes the storage without copying.
  explicit Array(Storage values) : data_(std::make_shared<Storage>(std::move(values))) {}
  // Copies the elements (a std::vector has another allocator).
  explicit Array(const std::vector<T>& values)
      : data_(std::make_shared<Storage>(values.begin(), values.end())) {}

  std::size_t size() const { return data_ ? data_->size() : 0; }
  bool empty() const { return size() == 0; }

  T* data() { return data_ ? data_->data() : nullptr; }
  const T* data() const { return data_ ? data_->data() : nullptr; }
  std::span<T> span() { return {data(), size()}; }
  std::span<const T> span() const { return {data(), size()}; }
  T& operator[](std::size_t i) { return (*data_)[i]; }
  const T& operator[](std::size_t i) const { return (*data_)[i]; }
  T* begin() { return data(); }
  T* end() { return data() + size(); }
  const T* begin() const { return data(); }
  const T* end() const { return data() + size(); }

  // The underlying vector, created on first use so that push_back works on an
  // empty array. Shared with every shallow copy.
  Storage& vector() {
    if (!data_) data_ = std::make_shared<Storage>();
    return *data_;
  }

  // Deep copy: the result shares nothing with this array.
  Array clone() const { return data_ ? Array(Storage(*data_)) : Array(); }

  // True when both arrays share the same storage (a shallow copy of each other).
  bool shares_with(const Array& other) const { return data_ && data_ == other.data_; }
  // Identity of the storage, for caches keyed on the data a renderer prepared.
  const void* identity() const { return data_.get(); }
  // A weak handle on the storage: a cache keyed on identity() keeps one to
  // learn when the storage is gone (and its address may be reused).
  std::weak_ptr<const void> watch() const { return data_; }

 private:
  std::shared_ptr<Storage> data_;
};

// The scalar types a volume's values may have.
enum class DataType : std::uint8_t { U8, I16, U16, I32, F32, F64 };

std::string_view to_string(DataType type);
std::size_t size_of(DataType type);

// A typed array of volume values: one of the six scalar types.
class ValueArray {
 public:
  using Variant = std::variant<Array<std::uint8_t>, Array<std::int16_t>, Array<std::uint16_t>,
                               Array<std::int32_t>, Array<float>, Array<double>>;

  ValueArray() : values_(Array<float>()) {}
  template <class T>
  ValueArray(Array<T> values) : values_(std::move(values)) {}  // NOLINT: implicit on purpose

  DataType type() const { return static_cast<DataType>(values_.index()); }
  std::size_t size() const {
    return std::visit([](const auto& a) { return a.size(); }, values_);
  }
  bool empty() const { return size() == 0; }
  double at(std::size_t i) const {
    return std::visit([i](const auto& a) { return static_cast<double>(a[i]); }, values_);
  }
  // Minimum and maximum over the finite values; {0, 0} when there are none.
  std::pair<double, double> finite_range() const;
  // Number of NaN or infinite values (always 0 for the integer types).
  std::size_t non_finite_count() const;

  template <class T>
  Array<T>* get_if() {
    return std::get_if<Array<T>>(&values_);
  }
  template <class T>
  const Array<T>* get_if() const {
    return std::get_if<Array<T>>(&values_);
  }
  Variant& variant() { return values_; }
  const Variant& variant() const { return values_; }

  ValueArray clone() const {
    return std::visit([](const auto& a) { return ValueArray(a.clone()); }, values_);
  }
  const void* identity() const {
    return std::visit([](const auto& a) { return a.identity(); }, values_);
  }

 private:
  Variant values_;
};

}  // namespace tsubu
