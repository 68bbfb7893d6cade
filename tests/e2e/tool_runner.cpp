// Child-process runner of the end-to-end tests (POSIX fork/exec, poll on a stderr pipe).
#include "tool_runner.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace facet::testing_support {

ToolRun run_tool(const std::vector<std::string>& argv, double timeout_s, const KillPlan& kill) {
  using Clock = std::chrono::steady_clock;
  ToolRun r;
  int out_pipe[2], err_pipe[2];
  if (argv.empty() || ::pipe(out_pipe) != 0) return r;
  if (::pipe(err_pipe) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return r;
  }
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return r;
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    ::close(out_pipe[1]);
    ::close(err_pipe[1]);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::fprintf(stderr, "cannot execute %s\n", args[0]);
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  bool armed = kill.delay_s >= 0 && kill.after_stderr_text.empty();
  auto armed_at = t0;
  bool out_open = true, err_open = true;
  char buf[4096];
  while (out_open || err_open) {
    const double now_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!r.killed && armed && std::chrono::duration<double>(Clock::now() - armed_at).count() >= kill.delay_s) {
      ::kill(pid, SIGKILL);
      r.killed = true;
    }
    if (!r.killed && now_s > timeout_s) {
      ::kill(pid, SIGKILL);
      r.killed = r.timed_out = true;
    }
    pollfd fds[2] = {{out_pipe[0], static_cast<short>(out_open ? POLLIN : 0), 0},
                     {err_pipe[0], static_cast<short>(err_open ? POLLIN : 0), 0}};
    const int n = ::poll(fds, 2, 2);
    if (n <= 0) continue;
    for (int k = 0; k < 2; ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t got = ::read(fds[k].fd, buf, sizeof buf);
      if (got <= 0) {
        (k == 0 ? out_open : err_open) = false;
        continue;
      }
      std::string& dst = k == 0 ? r.out : r.err;
      dst.append(buf, static_cast<size_t>(got));
      if (k == 1 && !armed && kill.delay_s >= 0 && dst.find(kill.after_stderr_text) != std::string::npos) {
        armed = true;
        armed_at = Clock::now();
      }
    }
  }
  // Output closed: the tool has ended (or closed its streams); a pending kill still applies.
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (!r.killed && armed && std::chrono::duration<double>(Clock::now() - armed_at).count() >= kill.delay_s) {
      ::kill(pid, SIGKILL);
      r.killed = true;
    }
    ::usleep(1000);
  }
  ::close(out_pipe[0]);
  ::close(err_pipe[0]);
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  if (!WIFSIGNALED(status)) r.killed = false;   // it ended on its own before the kill landed
  return r;
}

std::string line_with(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  if (at == std::string::npos) return "";
  const size_t b = text.rfind('\n', at);
  const size_t e = text.find('\n', at);
  return text.substr(b == std::string::npos ? 0 : b + 1, e == std::string::npos ? std::string::npos : e - b - 1);
}

}  // namespace facet::testing_support
