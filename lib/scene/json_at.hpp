// A JSON value together with its key path, so that every error in a scene file
// says where it is ("nodes[2].renderer.opacity: expected a number in [0, 1]").
// Internal to the library; nlohmann-json stays out of the public headers.
#pragma once

#include <initializer_list>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tsubu/core/error.hpp"
#include "tsubu/core/math.hpp"

namespace tsubu::detail {

class JsonAt {
 public:
  JsonAt(const nlohmann::json& value, std::string path, std::string file)
      : value_(&value), path_(std::move(path)), file_(std::move(file)) {}

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorKind::Parse, what,
                ErrorLocation{.file = file_, .line = {}, .byte_offset = {}, .key = path_});
  }

  bool is_object() const { return value_->is_object(); }
  bool is_array() const { return value_->is_array(); }
  bool is_string() const { return value_->is_string(); }
  bool has(const char* key) const { return value_->is_object() && value_->contains(key); }

  JsonAt at(const char* key) const {
    expect_object();
    auto it = value_->find(key);
    if (it == value_->end()) fail(std::string("missing required key '") + key + "'");
    return child(*it, key);
  }
  std::optional<JsonAt> find(const char* key) const {
    expect_object();
    auto it = value_->find(key);
    if (it == value_->end()) return std::nullopt;
    return child(*it, key);
  }
  std::size_t size() const {
    if (!value_->is_array()) fail("expected an array, got " + type_name());
    return value_->size();
  }
  JsonAt operator[](std::size_t i) const {
    return JsonAt((*value_)[i], path_ + "[" + std::to_string(i) + "]", file_);
  }

  // Rejects keys not in `allowed`: a misspelt key is an error, not silently ignored.
  void allow_only(std::initializer_list<const char*> allowed) const {
    expect_object();
    for (auto it = value_->begin(); it != value_->end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        child(it.value(), it.key().c_str()).fail("unknown key (expected one of: " + list + ")");
      }
    }
  }

  double number() const {
    if (!value_->is_number()) fail("expected a number, got " + type_name());
    const double d = value_->get<double>();
    if (!std::isfinite(d)) fail("expected a finite number");
    return d;
  }
  double number_in(double lo, double hi) const {
    const double d = number();
    if (d < lo || d > hi)
      fail("expected a number in [" + format(lo) + ", " + format(hi) + "], got " + format(d));
    return d;
  }
  long long integer_in(long long lo, long long hi) const {
    if (!value_->is_number_integer()) fail("expected an integer, got " + type_name());
    const long long v = value_->get<long long>();
    if (v < lo || v > hi)
      fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           std::to_string(v));
    return v;
  }
  bool boolean() const {
    if (!value_->is_boolean()) fail("expected true or false, got " + type_name());
    return value_->get<bool>();
  }
  std::string string() const {
    if (!value_->is_string()) fail("expected a string, got " + type_name());
    return value_->get<std::string>();
  }
  template <int N>
  glm::vec<N, float> vec() const {
    if (!value_->is_array() || value_->size() != std::size_t(N))
      fail("expected an array of " + std::to_string(N) + " numbers");
    glm::vec<N, float> v;
    for (int i = 0; i < N; ++i) v[i] = float((*this)[std::size_t(i)].number());
    return v;
  }
  // One of several names: the error lists them.
  template <class E>
  E choice(std::initializer_list<std::pair<const char*, E>> options) const {
    const std::string s = string();
    std::string list;
    for (const auto& [name, e] : options) {
      if (s == name) return e;
      list += (list.empty() ? "" : ", ") + std::string(name);
    }
    fail("unknown value '" + s + "' (expected one of: " + list + ")");
  }

 private:
  JsonAt child(const nlohmann::json& v, const std::string& key) const {
    return JsonAt(v, path_.empty() ? key : path_ + "." + key, file_);
  }
  void expect_object() const {
    if (!value_->is_object()) fail("expected an object, got " + type_name());
  }
  std::string type_name() const { return value_->type_name(); }
  static std::string format(double d) {
    std::string s = std::to_string(d);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }

  const nlohmann::json* value_;
  std::string path_;
  std::string file_;
};

}  // namespace tsubu::detail
