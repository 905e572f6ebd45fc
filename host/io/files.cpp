#include "host/io/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace pvn3d {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int e) {
  return std::strerror(e);
}

// What a non-regular file is, for the message.
std::string kind_of(mode_t mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "an unknown kind of file";
}

[[noreturn]] void refuse_kind(const std::string& path, mode_t mode) {
  if (S_ISDIR(mode)) throw FileError(path, "is a directory, not a file");
  throw FileError(path, "is " + kind_of(mode) + ", not a regular file");
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() {
    const int f = fd_;
    fd_ = -1;
    return f;
  }

 private:
  int fd_;
};

std::string parent_of(const std::string& path) {
  const fs::path p = fs::path(path).parent_path();
  return p.empty() ? "." : p.string();
}

}  // namespace

namespace detail {

void read_regular_file(const std::string& path, uint64_t max_bytes,
                       const std::function<char*(size_t)>& buffer) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
  const Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) {
    const int e = errno;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) refuse_kind(path, st.st_mode);
    throw FileError(path, "cannot open the file: " + errno_text(e));
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    throw FileError(path, "cannot read the file's status: " + errno_text(errno));
  if (!S_ISREG(st.st_mode)) refuse_kind(path, st.st_mode);
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (size > max_bytes)
    throw FileError(path, "is " + std::to_string(size) + " bytes, larger than the " +
                              std::to_string(max_bytes) + " this reader accepts");
  // Regular files never block; clear O_NONBLOCK anyway so a short read is a real one.
  ::fcntl(fd.get(), F_SETFL, ::fcntl(fd.get(), F_GETFL) & ~O_NONBLOCK);
  char* out = buffer(static_cast<size_t>(size));
  uint64_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd.get(), out + done, static_cast<size_t>(size - done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw FileError(path, "read failed: " + errno_text(errno));
    if (n == 0)
      throw FileError(path, "the file shrank while it was read (" + std::to_string(done) + " of " +
                                std::to_string(size) + " bytes)");
    done += static_cast<uint64_t>(n);
  }
}

}  // namespace detail

void require_regular_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw FileError(path, "cannot open the file: " + errno_text(errno));
  if (!S_ISREG(st.st_mode)) refuse_kind(path, st.st_mode);
}

void require_directory(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw FileError(path, "cannot open " + what + ": " + errno_text(errno));
  if (!S_ISDIR(st.st_mode)) throw FileError(path, "is " + kind_of(st.st_mode) + ", not " + what);
}

void check_output_file(const std::string& path, const std::string& option) {
  if (path.empty()) throw FileError(path, "an empty path (" + option + ")");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode))
      throw FileError(path, "is a directory (" + option + " names a file to write)");
    throw FileError(path, "is " + kind_of(st.st_mode) + ", not a file " + option + " can write");
  }
  const std::string dir = parent_of(path);
  if (::stat(dir.c_str(), &st) != 0)
    throw FileError(path, "its folder " + dir + " does not exist (" + option + ")");
  if (!S_ISDIR(st.st_mode)) throw FileError(path, dir + " is not a folder (" + option + ")");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw FileError(
        path, "cannot write in the folder " + dir + " (" + option + "): " + errno_text(errno));
}

bool same_file_path(const std::string& a, const std::string& b) {
  std::error_code ea, eb;
  const fs::path pa = fs::weakly_canonical(fs::absolute(a), ea);
  const fs::path pb = fs::weakly_canonical(fs::absolute(b), eb);
  if (ea || eb) return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
  return pa == pb;
}

void write_file_atomically(const std::string& path, std::span<const uint8_t> bytes) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(path);
  const fs::path temp =
      fs::path(parent_of(path)) / ("." + target.filename().string() + ".tmp-" +
                                   std::to_string(::getpid()) + "-" + std::to_string(counter++));
  Fd fd(::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666));
  if (fd.get() < 0) {
    const int e = errno;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
      throw FileError(path, "is a directory, not a file to write");
    throw FileError(path, "cannot create a file in " + parent_of(path) + ": " + errno_text(e));
  }
  auto fail = [&](const std::string& what) {
    const int e = errno;
    ::close(fd.release());
    ::unlink(temp.c_str());
    throw FileError(path, what + ": " + errno_text(e));
  };
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd.get(), bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed");
    done += static_cast<size_t>(n);
  }
  if (::close(fd.release()) != 0) {
    const int e = errno;
    ::unlink(temp.c_str());
    throw FileError(path, "write failed: " + errno_text(e));
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temp.c_str());
    throw FileError(path, "cannot replace the file: " + errno_text(e));
  }
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(
      path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace pvn3d
