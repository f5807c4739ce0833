#include "io/input_stream.hpp"

#include <algorithm>
#include <cerrno>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace tsubu::io {

namespace {
constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

bool is_space(int c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}
}  // namespace

InputStream InputStream::open_file(const std::string& path) {
  InputStream s;
  s.name_ = path;
  s.fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (s.fd_ < 0)
    throw Error(ErrorKind::Io, std::string("cannot open: ") + std::strerror(errno),
                file_location(path));
  struct stat st {};
  if (::fstat(s.fd_, &st) != 0 || !S_ISREG(st.st_mode))
    throw Error(ErrorKind::Io, "not a regular file", file_location(path));
  s.size_ = std::uint64_t(st.st_size);
  s.buffer_size_ = kBufferBytes;
  s.buffer_ = std::make_unique<unsigned char[]>(kBufferBytes);
  s.begin_ = s.cur_ = s.end_ = s.buffer_.get();
  return s;
}

InputStream InputStream::from_memory(std::string name, const void* data, std::size_t size) {
  InputStream s;
  s.name_ = std::move(name);
  s.size_ = size;
  s.begin_ = s.cur_ = static_cast<const unsigned char*>(data);
  s.end_ = s.begin_ + size;
  return s;
}

InputStream::InputStream(InputStream&& o) noexcept {
  *this = std::move(o);
}

InputStream& InputStream::operator=(InputStream&& o) noexcept {
  if (this == &o) return *this;
  if (fd_ >= 0) ::close(fd_);
  name_ = std::move(o.name_);
  fd_ = o.fd_;
  o.fd_ = -1;
  buffer_ = std::move(o.buffer_);
  buffer_size_ = o.buffer_size_;
  begin_ = o.begin_;
  cur_ = o.cur_;
  end_ = o.end_;
  window_offset_ = o.window_offset_;
  size_ = o.size_;
  line_ = o.line_;
  lines_known_ = o.lines_known_;
  token_ = std::move(o.token_);
  token_offset_ = o.token_offset_;
  token_line_ = o.token_line_;
  return *this;
}

InputStream::~InputStream() {
  if (fd_ >= 0) ::close(fd_);
}

bool InputStream::refill() {
  if (fd_ < 0) return false;  // memory: the window is everything
  window_offset_ += std::uint64_t(end_ - begin_);
  begin_ = cur_ = end_ = buffer_.get();
  while (true) {
    const ssize_t got = ::read(fd_, buffer_.get(), buffer_size_);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) fail(std::string("read failed: ") + std::strerror(errno), ErrorKind::Io);
    end_ = begin_ + got;
    return got > 0;
  }
}

ErrorLocation InputStream::where() const {
  ErrorLocation w = file_location(name_);
  if (lines_known_) w.line = line_;
  w.byte_offset = offset();
  return w;
}

ErrorLocation InputStream::token_where() const {
  ErrorLocation w = file_location(name_);
  if (lines_known_) w.line = token_line_;
  w.byte_offset = token_offset_;
  return w;
}

void InputStream::fail(const std::string& message, ErrorKind kind) const {
  throw Error(kind, message, where());
}

void InputStream::fail_at_token(const std::string& message, ErrorKind kind) const {
  throw Error(kind, message, token_where());
}

void InputStream::skip_whitespace() {
  while (true) {
    const int c = peek();
    if (c < 0 || !is_space(c)) return;
    get();
  }
}

std::string_view InputStream::next_token() {
  skip_whitespace();
  token_.clear();
  token_offset_ = offset();
  token_line_ = line_;
  while (true) {
    // Fast path: scan inside the window.
    const unsigned char* p = cur_;
    while (p != end_ && !is_space(*p)) ++p;
    token_.append(reinterpret_cast<const char*>(cur_), std::size_t(p - cur_));
    cur_ = p;
    if (p != end_ || !refill()) break;
    // A token longer than anything sensible is not a number or a keyword.
    if (token_.size() > 4096) fail_at_token("token longer than 4096 characters");
  }
  return token_;
}

std::string_view InputStream::expect_token(std::string_view what) {
  const std::string_view t = next_token();
  if (t.empty()) {
    std::string m = "unexpected end of file: expected ";
    m.append(what);
    fail(m);
  }
  return t;
}

bool InputStream::next_line(std::string& line) {
  line.clear();
  if (at_end()) return false;
  token_offset_ = offset();
  token_line_ = line_;
  while (true) {
    const unsigned char* p =
        static_cast<const unsigned char*>(std::memchr(cur_, '\n', std::size_t(end_ - cur_)));
    if (p) {
      line.append(reinterpret_cast<const char*>(cur_), std::size_t(p - cur_));
      cur_ = p + 1;
      ++line_;
      break;
    }
    line.append(reinterpret_cast<const char*>(cur_), std::size_t(end_ - cur_));
    cur_ = end_;
    if (line.size() > (std::size_t{1} << 20)) fail_at_token("line longer than 1 MiB");
    if (!refill()) break;
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

void InputStream::finish_line(std::string_view what) {
  while (true) {
    const int c = get();
    if (c == '\n' || c < 0) return;
    if (c == ' ' || c == '\t' || c == '\r') continue;
    std::string m = "expected the end of the line after ";
    m.append(what);
    m.append(", got '");
    m.push_back(char(c));
    m.append("'");
    fail(m);
  }
}

std::size_t InputStream::read_some(void* dst, std::size_t n) {
  auto* out = static_cast<unsigned char*>(dst);
  std::size_t done = 0;
  // Binary bytes may hold '\n': from here on a line number would be a guess.
  if (n > 0) lines_known_ = false;
  while (done < n) {
    std::size_t have = std::size_t(end_ - cur_);
    if (have == 0) {
      // Large blocks bypass the buffer: one copy, from the kernel to the object.
      if (fd_ >= 0 && n - done >= buffer_size_) {
        window_offset_ += std::uint64_t(end_ - begin_);
        begin_ = cur_ = end_ = buffer_.get();
        const ssize_t got = ::read(fd_, out + done, n - done);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) fail(std::string("read failed: ") + std::strerror(errno), ErrorKind::Io);
        if (got == 0) break;
        window_offset_ += std::uint64_t(got);
        done += std::size_t(got);
        continue;
      }
      if (!refill()) break;
      have = std::size_t(end_ - cur_);
    }
    const std::size_t k = std::min(have, n - done);
    std::memcpy(out + done, cur_, k);
    cur_ += k;
    done += k;
  }
  return done;
}

void InputStream::read_bytes(void* dst, std::size_t n, std::string_view what) {
  const std::uint64_t start = offset();
  if (n > remaining()) {
    std::ostringstream m;
    m << "truncated " << what << ": expected " << n << " bytes, only " << remaining() << " remain";
    fail(m.str());
  }
  const std::size_t got = read_some(dst, n);
  if (got != n) {
    std::ostringstream m;
    m << "truncated " << what << ": expected " << n << " bytes from byte " << start << ", got "
      << got;
    fail(m.str());
  }
}

const unsigned char* InputStream::ensure_slow(std::size_t n) {
  if (fd_ < 0 || n > buffer_size_) return nullptr;
  // Move the unread tail to the front of the buffer and fill up behind it.
  const std::size_t have = std::size_t(end_ - cur_);
  window_offset_ += std::uint64_t(cur_ - begin_);
  std::memmove(buffer_.get(), cur_, have);
  begin_ = cur_ = buffer_.get();
  end_ = begin_ + have;
  while (std::size_t(end_ - cur_) < n) {
    const ssize_t got =
        ::read(fd_, buffer_.get() + (end_ - begin_), buffer_size_ - std::size_t(end_ - begin_));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) fail(std::string("read failed: ") + std::strerror(errno), ErrorKind::Io);
    if (got == 0) return nullptr;
    end_ += got;
  }
  return cur_;
}

void InputStream::skip(std::uint64_t n, std::string_view what) {
  if (n > remaining()) {
    std::ostringstream m;
    m << "cannot skip " << n << " bytes (" << what << "): only " << remaining() << " remain";
    fail(m.str());
  }
  seek(offset() + n);
}

void InputStream::seek(std::uint64_t target) {
  lines_known_ = false;
  if (target > size_) target = size_;
  if (target >= window_offset_ && target <= window_offset_ + std::uint64_t(end_ - begin_)) {
    cur_ = begin_ + (target - window_offset_);
    return;
  }
  if (fd_ < 0) return;  // unreachable: memory windows hold everything
  if (::lseek(fd_, off_t(target), SEEK_SET) < 0)
    fail(std::string("seek failed: ") + std::strerror(errno), ErrorKind::Io);
  window_offset_ = target;
  begin_ = cur_ = end_ = buffer_.get();
}

void InputStream::require(std::uint64_t count, std::uint64_t min_bytes_each,
                          std::string_view what) const {
  if (min_bytes_each == 0) return;
  // A text list's last token needs no separator after it.
  const std::uint64_t room = remaining() + (min_bytes_each > 1 ? 1 : 0);
  if (count > room / min_bytes_each) {
    std::ostringstream m;
    m << "the header claims " << count << " " << what << " (at least " << min_bytes_each
      << " bytes each) but only " << remaining() << " bytes remain in the file";
    fail(m.str());
  }
}

}  // namespace tsubu::io
