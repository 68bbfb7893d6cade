// Replays files through the fuzz harness without libFuzzer (normal builds): every argument is a
// file or a directory whose regular files are replayed. Exit 0 when all ran (a crash aborts).
#include <dirent.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

int replay_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    return 1;
  }
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int failures = 0, count = 0;
  for (int i = 1; i < argc; ++i) {
    struct stat st {};
    if (stat(argv[i], &st) != 0) {
      std::fprintf(stderr, "missing %s\n", argv[i]);
      ++failures;
      continue;
    }
    if (S_ISDIR(st.st_mode)) {
      DIR* d = opendir(argv[i]);
      while (dirent* e = d ? readdir(d) : nullptr) {
        if (e->d_name[0] == '.') continue;
        const std::string p = std::string(argv[i]) + "/" + e->d_name;
        struct stat fs {};
        if (stat(p.c_str(), &fs) == 0 && S_ISREG(fs.st_mode)) failures += replay_file(p), ++count;
      }
      if (d) closedir(d);
    } else {
      failures += replay_file(argv[i]);
      ++count;
    }
  }
  std::printf("replayed %d inputs through the reader fuzz harness\n", count);
  return failures == 0 && count > 0 ? 0 : 1;
}
