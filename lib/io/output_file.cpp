#include "io/output_file.hpp"

#include <cerrno>
#include <charconv>
#include <cstdio>

namespace tsubu::io {

namespace {
Error io_error(const std::string& path, const std::string& what) {
  ErrorLocation w;
  w.file = path;
  return Error(ErrorKind::Io, what + ": " + std::strerror(errno), w);
}
}  // namespace

OutputFile::OutputFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp~") {
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) throw io_error(path_, "cannot create the file");
  buf_.reserve(1 << 20);
}

OutputFile::~OutputFile() {
  if (f_) std::fclose(f_);
  if (!committed_) std::remove(tmp_.c_str());
}

void OutputFile::flush() {
  if (!buf_.empty() && std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
    throw io_error(path_, "write failed");
  buf_.clear();
}

void OutputFile::write(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  if (buf_.size() + n > buf_.capacity()) flush();
  if (n >= buf_.capacity()) {
    if (std::fwrite(p, 1, n, f_) != n) throw io_error(path_, "write failed");
    return;
  }
  buf_.insert(buf_.end(), p, p + n);
}

void OutputFile::commit() {
  flush();
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (rc != 0) throw io_error(path_, "close failed");
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) throw io_error(path_, "rename failed");
  committed_ = true;
}

std::string format_number(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

std::string format_number(float v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

}  // namespace tsubu::io
