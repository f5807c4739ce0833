// Helpers for the importer tests: importing text held in the test, expecting
// an error with its location.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tsubu/io/importer.hpp"

namespace tsubu::test {

inline std::string io_data(const std::string& name) {
  return std::string(TSUBU_TEST_DATA_DIR) + "/io/" + name;
}

inline ImportResult import_text(const std::string& name, const std::string& text,
                                const ImportOptions& o = {}) {
  return import_memory(name, text.data(), text.size(), o);
}

// The error import_text() throws, or a failure when it does not throw.
inline Error import_error(const std::string& name, const std::string& text,
                          const ImportOptions& o = {}) {
  try {
    import_text(name, text, o);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << name << ": expected an error";
  return Error(ErrorKind::InvalidArgument, "no error");
}

inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace tsubu::test
