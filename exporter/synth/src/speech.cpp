// Reproducible speech for the synthetic subject (speech.h).
#include "speech.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace facet::exporter::synth {
namespace {

using format::Error;
using format::ErrorCode;

// The child's messages: a sequence of records, each a 1-byte tag then its payload.
//   'S' speech: u32 rate, u64 samples, samples (int16), u32 phonemes, each (u32 length, bytes,
//       f64 start, f64 end)
//   'E' error: u32 code, u32 length, message bytes
class Writer {
 public:
  explicit Writer(int fd) : fd_(fd) {}
  void put(const void* data, size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0 && ok_) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        ok_ = false;
        return;
      }
      p += w;
      n -= static_cast<size_t>(w);
    }
  }
  template <typename T>
  void put(T v) {
    put(&v, sizeof v);
  }
  bool ok() const { return ok_; }

 private:
  int fd_;
  bool ok_ = true;
};

class Reader {
 public:
  explicit Reader(std::vector<char> bytes) : b_(std::move(bytes)) {}
  bool get(void* out, size_t n) {
    if (pos_ + n > b_.size()) return false;
    std::memcpy(out, b_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  template <typename T>
  bool get(T* v) {
    return get(v, sizeof *v);
  }
  bool done() const { return pos_ == b_.size(); }

 private:
  std::vector<char> b_;
  size_t pos_ = 0;
};

// Progress of the speaking: on a terminal one line rewritten in place (the rendering's progress
// takes the line over), in a log a line per tenth of the sentences.
void say_spoken(size_t done, size_t total) {
  static const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (tty)
    std::fprintf(stderr, "\rsynth: spoke %zu/%zu sentences", done, total);
  else if (done == total || done % std::max<size_t>(1, total / 10) == 0)
    std::fprintf(stderr, "synth: spoke %zu/%zu sentences\n", done, total);
  std::fflush(stderr);
}

Error speak_here(const std::vector<std::string>& texts, const std::string& voice,
                 const std::vector<text::SpeakOptions>& options, bool progress, std::vector<text::Speech>* out) {
  out->assign(texts.size(), text::Speech{});
  for (size_t i = 0; i < texts.size(); ++i) {
    const Error e = text::speak(texts[i], voice, &(*out)[i], options[i]);
    if (!e.ok()) return e;
    if (progress) {
      say_spoken(i + 1, texts.size());
    }
  }
  return Error{};
}

}  // namespace

Error speak_fresh(const std::vector<std::string>& texts, const std::string& voice,
                  const std::vector<text::SpeakOptions>& options, bool progress, std::vector<text::Speech>* out) {
  int fds[2];
  if (::pipe(fds) != 0) return speak_here(texts, voice, options, progress, out);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return speak_here(texts, voice, options, progress, out);
  }
  if (pid == 0) {
    // Child: speak, stream the results, leave without running the parent's exit handlers.
    ::close(fds[0]);
    Writer w(fds[1]);
    for (size_t i = 0; i < texts.size() && w.ok(); ++i) {
      text::Speech s;
      const Error e = text::speak(texts[i], voice, &s, options[i]);
      if (!e.ok()) {
        w.put('E');
        w.put(static_cast<uint32_t>(e.code));
        w.put(static_cast<uint32_t>(e.message.size()));
        w.put(e.message.data(), e.message.size());
        break;
      }
      w.put('S');
      w.put(static_cast<uint32_t>(s.sample_rate_hz));
      w.put(static_cast<uint64_t>(s.samples.size()));
      w.put(s.samples.data(), s.samples.size() * sizeof(int16_t));
      w.put(static_cast<uint32_t>(s.phonemes.size()));
      for (const TimedPhoneme& p : s.phonemes) {
        w.put(static_cast<uint32_t>(p.symbol.size()));
        w.put(p.symbol.data(), p.symbol.size());
        w.put(p.start_s);
        w.put(p.end_s);
      }
      if (progress) {
        say_spoken(i + 1, texts.size());
      }
    }
    ::close(fds[1]);
    ::_exit(w.ok() ? 0 : 1);
  }
  ::close(fds[1]);
  std::vector<char> bytes;
  char buf[65536];
  while (true) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.insert(bytes.end(), buf, buf + n);
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  out->assign(texts.size(), text::Speech{});
  Reader r(std::move(bytes));
  for (size_t i = 0; i < texts.size(); ++i) {
    char tag = 0;
    if (!r.get(&tag)) return Error::make(ErrorCode::kInternal, "the speech process ended early (sentence " + std::to_string(i + 1) + ")");
    if (tag == 'E') {
      uint32_t code = 0, len = 0;
      std::string msg;
      if (r.get(&code) && r.get(&len) && len < (1u << 20)) {
        msg.resize(len);
        r.get(msg.data(), len);
      }
      return Error::make(static_cast<ErrorCode>(code), msg);
    }
    text::Speech& s = (*out)[i];
    uint32_t rate = 0, phones = 0;
    uint64_t samples = 0;
    bool ok = tag == 'S' && r.get(&rate) && r.get(&samples) && samples < (1ull << 32);
    if (ok) {
      s.sample_rate_hz = rate;
      s.samples.resize(static_cast<size_t>(samples));
      ok = r.get(s.samples.data(), s.samples.size() * sizeof(int16_t)) && r.get(&phones) && phones < (1u << 20);
    }
    for (uint32_t k = 0; ok && k < phones; ++k) {
      TimedPhoneme p;
      uint32_t len = 0;
      ok = r.get(&len) && len < 64;
      if (ok) {
        p.symbol.resize(len);
        ok = r.get(p.symbol.data(), len) && r.get(&p.start_s) && r.get(&p.end_s);
      }
      s.phonemes.push_back(std::move(p));
    }
    if (!ok) return Error::make(ErrorCode::kInternal, "malformed reply from the speech process");
  }
  if (progress) std::fprintf(stderr, "\n");
  return Error{};
}

}  // namespace facet::exporter::synth
