// FrameSink implementations (frame_sink.h): the ffmpeg pipe and the PNG folder.
#include "frame_sink.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "facet/format/image_codec.h"

namespace facet::samples {
namespace {

class Mp4Sink : public FrameSink {
 public:
  Mp4Sink(pid_t pid, int fd, size_t frame_bytes) : pid_(pid), fd_(fd), frame_bytes_(frame_bytes) {}
  ~Mp4Sink() override {
    std::string ignored;
    if (fd_ >= 0) finish(&ignored);
  }

  bool write(const uint8_t* rgb, std::string* problem) override {
    size_t done = 0;
    while (done < frame_bytes_) {
      const ssize_t n = ::write(fd_, rgb + done, frame_bytes_ - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        *problem = std::string("ffmpeg stopped taking frames (") + std::strerror(errno) +
                   "); its messages are above";
        return false;
      }
      done += static_cast<size_t>(n);
    }
    return true;
  }

  bool finish(std::string* problem) override {
    if (fd_ < 0) return false;
    ::close(fd_);
    fd_ = -1;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      *problem = "ffmpeg failed (exit status " +
                 std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
      return false;
    }
    return true;
  }

 private:
  pid_t pid_;
  int fd_;
  size_t frame_bytes_;
};

class PngFolderSink : public FrameSink {
 public:
  PngFolderSink(std::string folder, uint32_t w, uint32_t h) : folder_(std::move(folder)), w_(w), h_(h) {}

  bool write(const uint8_t* rgb, std::string* problem) override {
    std::vector<uint8_t> png;
    const format::Error err = format::encode_png(rgb, w_, h_, 3, &png);
    if (!err.ok()) {
      *problem = "PNG encoding failed: " + err.to_string();
      return false;
    }
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05u.png", index_++);
    return write_file(folder_ + name, png.data(), png.size(), problem);
  }
  bool finish(std::string*) override { return true; }

 private:
  std::string folder_;
  uint32_t w_, h_;
  uint32_t index_ = 0;
};

bool make_dirs(const std::string& path, std::string* problem) {
  std::string partial;
  for (size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && ::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
        *problem = "cannot create folder " + partial + ": " + std::strerror(errno);
        return false;
      }
    }
    if (i < path.size()) partial += path[i];
  }
  return true;
}

}  // namespace

bool make_parent_folders(const std::string& path, std::string* problem) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos || slash == 0) return true;
  return make_dirs(path.substr(0, slash), problem);
}

std::string find_program(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::string dirs = path;
  size_t start = 0;
  while (start <= dirs.size()) {
    size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
    const std::string full = dir + "/" + program;
    struct stat st {};
    if (::stat(full.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(full.c_str(), X_OK) == 0) return full;
    start = end + 1;
  }
  return {};
}

std::unique_ptr<FrameSink> open_mp4_sink(const std::string& mp4_path, uint32_t width_px,
                                         uint32_t height_px, double fps,
                                         const std::string& wav_path, std::string* problem) {
  const std::string ffmpeg = find_program("ffmpeg");
  if (ffmpeg.empty()) {
    *problem = "the ffmpeg program is not on PATH; install it (scripts/setup does: apt-get install ffmpeg) "
               "or give -o a folder name to write PNG frames instead of an mp4";
    return nullptr;
  }
  if (width_px % 2 != 0 || height_px % 2 != 0) {
    *problem = "mp4 output (yuv420p) needs an even width and height";
    return nullptr;
  }
  const std::string size = std::to_string(width_px) + "x" + std::to_string(height_px);
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size, "-r", rate,
                                   "-i", "pipe:0", "-i", wav_path,
                                   "-map", "0:v:0", "-map", "1:a:0",
                                   "-c:v", "libx264", "-preset", "medium", "-crf", "18", "-pix_fmt", "yuv420p",
                                   "-c:a", "aac", "-b:a", "128k", "-movflags", "+faststart", mp4_path};
  int fds[2];
  if (::pipe(fds) != 0) {
    *problem = std::string("pipe() failed: ") + std::strerror(errno);
    return nullptr;
  }
  // A dying ffmpeg must turn into a write error, not kill us.
  ::signal(SIGPIPE, SIG_IGN);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    *problem = std::string("fork() failed: ") + std::strerror(errno);
    return nullptr;
  }
  if (pid == 0) {
    ::dup2(fds[0], 0);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(ffmpeg.c_str(), argv.data());
    std::fprintf(stderr, "facet-talk: cannot run %s: %s\n", ffmpeg.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[0]);
  ::fcntl(fds[1], F_SETFD, FD_CLOEXEC);
  return std::make_unique<Mp4Sink>(pid, fds[1], size_t{3} * width_px * height_px);
}

std::unique_ptr<FrameSink> open_png_folder_sink(const std::string& folder, uint32_t width_px,
                                                uint32_t height_px, std::string* problem) {
  if (!make_dirs(folder, problem)) return nullptr;
  return std::make_unique<PngFolderSink>(folder, width_px, height_px);
}

bool write_file(const std::string& path, const uint8_t* data, size_t size, std::string* problem) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    *problem = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = std::fwrite(data, 1, size, f) == size;
  if (std::fclose(f) != 0 || !ok) {
    *problem = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace facet::samples
