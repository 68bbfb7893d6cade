// The alignment readers' refusals (facet/alignment.h): HTK times that are not whole 100 ns units
// (a file in seconds), a byte order mark, and paths that are not regular files.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "facet/alignment.h"

namespace {

using facet::format::ErrorCode;

TEST(Alignment, HtkTimesAreWholeHundredNanoseconds) {
  std::vector<facet::TimedPhoneme> p;
  facet::format::Error e = facet::parse_htk_lab("0 2000000 sil\n2000000.0 4000000 m\n", "a.lab", &p);
  ASSERT_TRUE(e.ok()) << e.to_string();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[1].start_s, 0.2);
  EXPECT_DOUBLE_EQ(p[1].end_s, 0.4);
  // The same file in seconds used to play as 40 microseconds of speech.
  e = facet::parse_htk_lab("0.0 0.2 sil\n0.2 0.4 m\n", "s.lab", &p);
  EXPECT_EQ(e.code, ErrorCode::kInvalidValue);
  EXPECT_EQ(e.pointer, "s.lab:1");
  EXPECT_NE(e.message.find("end time '0.2' is not a whole number of 100 ns units"), std::string::npos) << e.message;
  EXPECT_TRUE(p.empty());
  e = facet::parse_htk_lab("0 1000000 sil\n1000000 1500000.5 m\n", "h.lab", &p);
  EXPECT_EQ(e.pointer, "h.lab:2");
  e = facet::parse_htk_lab("0 1e6 sil\n", "x.lab", &p);   // whole, in exponent notation
  EXPECT_TRUE(e.ok()) << e.to_string();
  e = facet::parse_htk_lab("0 abc sil\n", "x.lab", &p);
  EXPECT_NE(e.message.find("malformed end time 'abc'"), std::string::npos) << e.message;
}

TEST(Alignment, AByteOrderMarkIsSkipped) {
  std::vector<facet::TimedPhoneme> p;
  const facet::format::Error e = facet::parse_htk_lab("\xEF\xBB\xBF" "0 1000000 sil\n1000000 2000000 a\n", "b.lab", &p);
  ASSERT_TRUE(e.ok()) << e.to_string();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1].symbol, "a");
}

TEST(Alignment, OnlyRegularFilesAreRead) {
  std::vector<facet::TimedPhoneme> p;
  // A directory named like an alignment used to read as "no phonemes"; a device as endless bytes.
  const std::string dir = ::testing::TempDir() + "facet_alignment_dir.lab";
  std::remove(dir.c_str());
  ASSERT_EQ(std::system(("mkdir -p '" + dir + "'").c_str()), 0);
  facet::format::Error e = facet::parse_alignment_file(dir, &p);
  EXPECT_EQ(e.code, ErrorCode::kIoError);
  EXPECT_NE(e.message.find("not a regular file"), std::string::npos) << e.message;
  std::system(("rmdir '" + dir + "'").c_str());
  e = facet::parse_alignment_file("/nonexistent/x.lab", &p);
  EXPECT_EQ(e.code, ErrorCode::kIoError);
  const std::string file = ::testing::TempDir() + "facet_alignment_test.lab";
  FILE* f = std::fopen(file.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fputs("0 1000000 sil\n1000000 3000000 m\n", f);
  std::fclose(f);
  e = facet::parse_alignment_file(file, &p);
  ASSERT_TRUE(e.ok()) << e.to_string();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[1].end_s, 0.3);
  std::remove(file.c_str());
}

}  // namespace
