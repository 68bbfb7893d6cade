// Test helper: runs a command-line tool of the build as a child process, captures its output, and
// optionally kills it (SIGKILL) a given time after a given line appears on its stderr — the way a
// user's Ctrl-C, a crash or a power cut interrupts an export.
#pragma once

#include <string>
#include <vector>

namespace facet::testing_support {

struct ToolRun {
  int exit_code = -1;       // exit status when the tool exited, else -1
  int signal = 0;           // the signal that ended it, else 0
  bool killed = false;      // true when run_tool sent the kill
  bool timed_out = false;   // killed because it ran past the timeout
  double seconds = 0;       // wall time until it ended
  std::string out, err;     // stdout and stderr
};

struct KillPlan {
  std::string after_stderr_text;   // empty: count from the start
  double delay_s = -1;             // < 0: never kill (run to completion)
};

// Runs argv[0] with arguments argv[1..] (argv[0] is a path, no PATH search). Never throws.
ToolRun run_tool(const std::vector<std::string>& argv, double timeout_s, const KillPlan& kill = {});

// The first line of `text` containing `needle`, or "" (for messages in test failures).
std::string line_with(const std::string& text, const std::string& needle);

}  // namespace facet::testing_support
