// read_glb_file / write_glb_file: atomic write, round trip through a file, I/O errors.
#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "facet/format/gltf_io.h"
#include "facet/format/synthetic_asset.h"
#include "format_test_support.h"

namespace facet::format {
namespace {

std::string temp_dir() {
  char tmpl[] = "/tmp/facet_glb_file_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "";
}

size_t count_entries(const std::string& dir) {
  size_t n = 0;
  DIR* d = opendir(dir.c_str());
  while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
  closedir(d);
  return n;
}

// The second write replaces the first in place: one file, no temporary left behind, and the
// replaced file's permissions kept (a new file gets 0666 less the umask).
TEST(GlbFile, WriteThenReadGivesTheSameAssetAndLeavesNoTempFile) {
  const std::string dir = temp_dir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/a.glb";
  const Asset a = make_synthetic_asset({});
  ASSERT_TRUE(write_glb_file(a, path).ok());
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 07777, 0666 & ~mask);
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  ASSERT_TRUE(write_glb_file(a, path).ok());
  EXPECT_EQ(count_entries(dir), 1u);
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  Asset b;
  const Error e = read_glb_file(path, &b);
  ASSERT_TRUE(e.ok()) << e.to_string();
  testing::expect_same_asset(a, b);
  unlink(path.c_str());
  rmdir(dir.c_str());
}

TEST(GlbFile, MissingFileIsAnIoError) {
  Asset b;
  const Error e = read_glb_file("/nonexistent/dir/x.glb", &b);
  EXPECT_EQ(e.code, ErrorCode::kIoError);
  EXPECT_EQ(e.pointer, "/nonexistent/dir/x.glb");
}

TEST(GlbFile, UnwritableDirectoryIsAnIoError) {
  const Asset a = make_synthetic_asset({});
  EXPECT_EQ(write_glb_file(a, "/nonexistent/dir/x.glb").code, ErrorCode::kIoError);
}

TEST(GlbFile, DirectoryIsNotReadable) {
  Asset b;
  EXPECT_EQ(read_glb_file("/tmp", &b).code, ErrorCode::kIoError);
}

}  // namespace
}  // namespace facet::format
