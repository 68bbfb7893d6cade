// File wrappers of read_glb / write_glb. Writing is atomic: temp file in the same directory,
// fsync, rename (POSIX), so a crash never leaves a half-written asset under the final name.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>
#include <vector>

#include "facet/format/gltf_io.h"
#include "glb_container.h"

namespace facet::format {

Error read_file_bytes(const std::string& path, uint64_t max_bytes, const std::string& limit_name,
                      std::vector<uint8_t>* out) {
  if (out == nullptr) return Error::make(ErrorCode::kInvalidArgument, "out is null");
  out->clear();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Error::make(ErrorCode::kIoError, "cannot open: " + std::string(std::strerror(errno)), path);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error::make(ErrorCode::kIoError, "not a regular file", path);
  }
  if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    ::close(fd);
    return Error::make(ErrorCode::kLimitExceeded, "file is larger than the " + limit_name + " limit", path);
  }
  std::vector<uint8_t> bytes(static_cast<size_t>(st.st_size));
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return Error::make(ErrorCode::kIoError, "read failed: " + std::string(n < 0 ? std::strerror(errno) : "unexpected end"), path);
    }
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  *out = std::move(bytes);
  return {};
}

Error read_glb_file(const std::string& path, Asset* out) {
  if (out == nullptr) return Error::make(ErrorCode::kInvalidArgument, "out is null");
  std::vector<uint8_t> bytes;
  const Error e = read_file_bytes(path, detail::kMaxGlbBytes, "1 GiB", &bytes);
  if (!e.ok()) return e;
  return read_glb(bytes.data(), bytes.size(), out);
}

Error write_glb_file(const Asset& asset, const std::string& path) {
  std::vector<uint8_t> bytes;
  Error e = write_glb(asset, &bytes);
  if (!e.ok()) return e;
  std::string tmpl = path + ".tmp-XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return Error::make(ErrorCode::kIoError, "cannot create a temporary file: " + std::string(std::strerror(errno)), path);
  const std::string tmp(name.data());
  size_t put = 0;
  while (put < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + put, bytes.size() - put);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return Error::make(ErrorCode::kIoError, "write failed: " + why, path);
    }
    put += static_cast<size_t>(n);
  }
  // mkstemp creates 0600. An asset that replaces a file keeps that file's permissions; a new one
  // gets ordinary permissions (0666 less the umask).
  struct stat old {};
  if (::stat(path.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
    ::fchmod(fd, old.st_mode & 07777);
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    return Error::make(ErrorCode::kIoError, "fsync/close failed: " + std::string(std::strerror(errno)), path);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Error::make(ErrorCode::kIoError, "rename failed: " + why, path);
  }
  return {};
}

}  // namespace facet::format
