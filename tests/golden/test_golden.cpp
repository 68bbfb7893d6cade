// The committed golden asset: regenerating it gives the same bytes; it reads and validates;
// facet-validate exits 0 on it and 1 on damaged copies, naming the problem.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "facet/format/gltf_io.h"
#include "facet/format/synthetic_asset.h"
#include "facet/format/validate.h"

namespace facet::format {
namespace {

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Runs facet-validate on `path`; returns its exit status and stdout.
int run_validate(const std::string& path, std::string* output) {
  const std::string cmd = std::string("\"") + FACET_VALIDATE_EXE + "\" \"" + path + "\"";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  output->clear();
  while (size_t n = fread(buf, 1, sizeof(buf), p)) output->append(buf, n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Golden, RegeneratingGivesTheSameBytes) {
  const std::vector<uint8_t> committed = read_bytes(FACET_GOLDEN_ASSET);
  ASSERT_FALSE(committed.empty());
  std::vector<uint8_t> now;
  ASSERT_TRUE(write_glb(make_synthetic_asset({}), &now).ok());
  EXPECT_EQ(now.size(), committed.size());
  EXPECT_TRUE(now == committed) << "tests/golden/facet_golden_v1.glb is out of date (facet-golden --out ...)";
}

TEST(Golden, ReadsAndValidates) {
  Asset a;
  const Error e = read_glb_file(FACET_GOLDEN_ASSET, &a);
  ASSERT_TRUE(e.ok()) << e.to_string();
  const ValidationReport r = validate(a);
  EXPECT_EQ(r.num_errors(), 0) << r.to_text();
  EXPECT_EQ(r.num_warnings(), 0) << r.to_text();
}

TEST(Golden, FacetValidateExitsZero) {
  std::string out;
  EXPECT_EQ(run_validate(FACET_GOLDEN_ASSET, &out), 0) << out;
  EXPECT_NE(out.find("VALID"), std::string::npos);
}

TEST(Golden, DamagedCopyExitsOneNamingTheProblem) {
  Asset a;
  ASSERT_TRUE(read_glb_file(FACET_GOLDEN_ASSET, &a).ok());
  a.shape.eigenvalues[1] = -a.shape.eigenvalues[1];
  const std::string path = std::string(FACET_TEST_TMP_DIR) + "/golden_negative_eigenvalue.glb";
  ASSERT_TRUE(write_glb_file(a, path).ok());
  std::string out;
  EXPECT_EQ(run_validate(path, &out), 1) << out;
  EXPECT_NE(out.find("FACET_EIGENVALUE_NOT_POSITIVE"), std::string::npos) << out;
  EXPECT_NE(out.find("/extensions/FACET_talking_head/shape/eigenvalues"), std::string::npos) << out;
}

TEST(Golden, TruncatedCopyExitsOneNamingTheProblem) {
  std::vector<uint8_t> b = read_bytes(FACET_GOLDEN_ASSET);
  b.resize(b.size() - 1000);
  const std::string path = std::string(FACET_TEST_TMP_DIR) + "/golden_truncated.glb";
  write_bytes(path, b);
  std::string out;
  EXPECT_EQ(run_validate(path, &out), 1) << out;
  EXPECT_NE(out.find("TRUNCATED"), std::string::npos) << out;
}

TEST(Golden, FlippedByteInBinaryChunkIsReported) {
  // Damage the first face-mesh triangle index (bytes right after the three vertex arrays).
  Asset a;
  ASSERT_TRUE(read_glb_file(FACET_GOLDEN_ASSET, &a).ok());
  std::vector<uint8_t> b = read_bytes(FACET_GOLDEN_ASSET);
  const uint32_t json_len = uint32_t{b[12]} | (uint32_t{b[13]} << 8) | (uint32_t{b[14]} << 16) | (uint32_t{b[15]} << 24);
  const size_t bin = 20 + json_len + 8;
  const size_t L = a.shape.vertex_count;
  const size_t indices_at = bin + L * 12 + L * 8 * 2;  // POSITION, TEXCOORD_0, TEXCOORD_1 (4-aligned)
  b[indices_at] = 0xFF;
  b[indices_at + 1] = 0x7F;
  const std::string path = std::string(FACET_TEST_TMP_DIR) + "/golden_bad_index.glb";
  write_bytes(path, b);
  std::string out;
  EXPECT_EQ(run_validate(path, &out), 1) << out;
  EXPECT_NE(out.find("INDEX_OUT_OF_RANGE"), std::string::npos) << out;
}

TEST(Golden, MissingFileExitsTwo) {
  std::string out;
  EXPECT_EQ(run_validate(std::string(FACET_TEST_TMP_DIR) + "/does_not_exist.glb", &out), 2) << out;
}

}  // namespace
}  // namespace facet::format
