// Issue 8, "Interrupted export": killing facet-export at any moment leaves either the previous
// asset or the new, complete one at the output path — never a broken file. An export is killed
// (SIGKILL, nothing can be cleaned up) at seven moments: early, inside the texture space, inside
// the fitting, at three delays after packing starts (while the asset is encoded, written and
// renamed) and just after the rename. After each kill the output path must hold the previous asset byte for
// byte, or an asset that validates and loads.
#include <dirent.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "facet/avatar.hpp"
#include "tool_runner.h"

using facet::testing_support::KillPlan;
using facet::testing_support::run_tool;
using facet::testing_support::ToolRun;

namespace {

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool exists(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0;
}

// Files in `dir` whose name starts with `prefix` (left-over temporaries of a killed write).
std::vector<std::string> files_starting_with(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n.compare(0, prefix.size(), prefix) == 0) names.push_back(n);
    }
    ::closedir(d);
  }
  return names;
}

const std::string kCorpus = std::string(FACET_E2E_DIR) + "/corpus";

}  // namespace

TEST(InterruptedExport, KilledAtAnyMomentLeavesTheOldOrTheNewAsset) {
#ifndef FACET_E2E_HAVE_CORPUS
  GTEST_SKIP() << "facet-corpus is not built, so there is no synthetic corpus";
#endif
  ASSERT_TRUE(exists(kCorpus + "/manifest.json")) << "the e2e.synth_small_corpus fixture did not run";
  const std::string dir = std::string(FACET_E2E_DIR) + "/interrupted";
  ::mkdir(dir.c_str(), 0755);
  for (const std::string& n : files_starting_with(dir, "subject.glb")) std::remove((dir + "/" + n).c_str());
  const std::string glb = dir + "/subject.glb";
  // The previous asset: a different subject (fewer prototypes and modes), so old and new differ.
  const ToolRun first = run_tool({FACET_EXPORT_BIN, kCorpus, "-o", glb, "--prototypes", "6", "--modes", "2",
                                  "--threads", "2", "--quiet"},
                                 600);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::vector<char> previous = read_bytes(glb);
  ASSERT_GT(previous.size(), 1000u);

  // The interrupted exports: 12 prototypes keep each run short.
  const std::vector<std::string> args = {FACET_EXPORT_BIN, kCorpus, "-o", glb, "--prototypes", "12", "--threads", "2"};
  struct Moment {
    const char* after;
    double delay_s;
  };
  const std::vector<Moment> moments = {
      {"", 0.2},                      // while the corpus is being checked
      {"[texture_space] ...", 0.3},   // inside the streamed PCA
      {"[fitting] ...", 0.5},         // inside the parallel fitting
      {"[packing] ...", 0.0},         // the moment packing starts
      {"[packing] ...", 0.1},         // PNG encoding
      {"[packing] ...", 0.4},         // validation, writing the temporary file, the rename
      {"(validated)", 0.0},           // just after the rename: the new asset must be complete
  };
  int killed = 0, old_kept = 0, new_found = 0;
  for (const Moment& m : moments) {
    const ToolRun run = run_tool(args, 600, KillPlan{m.after, m.delay_s});
    SCOPED_TRACE(std::string("killed ") + std::to_string(m.delay_s) + " s after '" + m.after + "'");
    ASSERT_FALSE(run.timed_out);
    if (run.killed) {
      ++killed;
      EXPECT_EQ(run.signal, 9);
    } else {
      EXPECT_EQ(run.exit_code, 0) << run.err;
    }
    ASSERT_TRUE(exists(glb)) << "the output path is gone";
    const std::vector<char> now = read_bytes(glb);
    if (now == previous) {
      ++old_kept;
      continue;
    }
    // Not the previous asset: it must be the complete new one.
    ++new_found;
    const ToolRun val = run_tool({FACET_VALIDATE_BIN, glb}, 60);
    EXPECT_EQ(val.exit_code, 0) << val.out;
    facet::Avatar avatar;
    const facet::Error err = facet::Avatar::load_file(glb, &avatar);
    ASSERT_TRUE(err.ok()) << err.message;
    EXPECT_EQ(avatar.prototype_count(), 12u);
    // Put the previous asset back so that every moment starts from the same state.
    std::ofstream(glb, std::ios::binary).write(previous.data(), static_cast<std::streamsize>(previous.size()));
  }
  std::printf("interrupted exports: %d killed, %d left the previous asset, %d the new one\n", killed, old_kept,
              new_found);
  // The early moments are always before the write, so those kills did land.
  EXPECT_GE(killed, 3);
  EXPECT_GE(old_kept, 3);
  // An uninterrupted run replaces the asset with the new one.
  const ToolRun full = run_tool(args, 600);
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_NE(read_bytes(glb), previous);
  facet::Avatar avatar;
  EXPECT_TRUE(facet::Avatar::load_file(glb, &avatar).ok());
  // A killed write may leave its temporary file (subject.glb.tmp-XXXXXX) but never a file that
  // could be mistaken for the asset; the tool's next successful run does not depend on them.
  for (const std::string& n : files_starting_with(dir, "subject.glb"))
    if (n != "subject.glb") {
      EXPECT_EQ(n.rfind("subject.glb.tmp-", 0), 0u) << n;
    }
}
