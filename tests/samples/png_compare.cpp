// Compares two PNG images of the same size: prints the PSNR (dB) and the mean absolute
// difference (8-bit levels per channel) and checks them against bounds.
//
//   png_compare A.png B.png [--min-psnr DB] [--max-psnr DB] [--max-mean-abs L] [--min-mean-abs L]
//
// Exit 0 when every bound given holds, 1 when one fails or an image cannot be read.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "facet/format/gltf_io.h"
#include "facet/format/image_codec.h"

namespace {

bool read_png(const std::string& path, std::vector<uint8_t>* rgb, uint32_t* w, uint32_t* h) {
  facet::format::Image img;   // a folder or a device is refused before a byte is read
  if (!facet::format::read_file_bytes(path, uint64_t{1} << 30, "1 GiB", &img.encoded).ok()) return false;
  uint32_t c = 0;
  if (!facet::format::probe_image(img.encoded.data(), img.encoded.size(), w, h, &c).ok()) return false;
  img.mime_type = "image/png";
  img.width_px = *w;
  img.height_px = *h;
  img.channels = 3;
  return facet::format::decode_image(img, rgb).ok();
}

}  // namespace

int usage(const char* problem) {
  if (problem) std::fprintf(stderr, "png_compare: %s\n", problem);
  std::fprintf(stderr, "usage: png_compare A.png B.png [--min-psnr DB] [--max-psnr DB] [--max-mean-abs L] "
                       "[--min-mean-abs L]\n");
  return 2;
}

int main(int argc, char** argv) {
  if (argc < 3) return usage(nullptr);
  // The bounds first, whole: a bound without a value, or a value that is not a number, is an
  // error, not a bound that always passes.
  std::vector<std::pair<std::string, double>> bounds;
  for (int i = 3; i < argc; i += 2) {
    const std::string opt = argv[i];
    if (opt != "--min-psnr" && opt != "--max-psnr" && opt != "--max-mean-abs" && opt != "--min-mean-abs")
      return usage(("unknown option or extra argument '" + opt + "'").c_str());
    if (i + 1 >= argc) return usage((opt + " needs a value").c_str());
    char* end = nullptr;
    const double v = std::strtod(argv[i + 1], &end);
    if (end == argv[i + 1] || *end != '\0' || !std::isfinite(v))
      return usage((opt + " needs a number, got '" + argv[i + 1] + "'").c_str());
    bounds.emplace_back(opt, v);
  }
  std::vector<uint8_t> a, b;
  uint32_t aw = 0, ah = 0, bw = 0, bh = 0;
  if (!read_png(argv[1], &a, &aw, &ah) || !read_png(argv[2], &b, &bw, &bh)) {
    std::fprintf(stderr, "png_compare: cannot read %s or %s as PNG\n", argv[1], argv[2]);
    return 1;
  }
  if (aw != bw || ah != bh) {
    std::fprintf(stderr, "png_compare: sizes differ: %ux%u vs %ux%u\n", aw, ah, bw, bh);
    return 1;
  }
  double sq = 0, ab = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = static_cast<double>(a[i]) - b[i];
    sq += d * d, ab += std::fabs(d);
  }
  const double n = static_cast<double>(a.size());
  const double psnr = sq <= 0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / (sq / n));
  const double mean_abs = ab / n;
  std::printf("png_compare: %s vs %s: PSNR %.2f dB, mean |diff| %.3f\n", argv[1], argv[2], psnr, mean_abs);
  int fail = 0;
  for (const auto& [opt, v] : bounds) {
    bool ok = true;
    if (opt == "--min-psnr") ok = psnr >= v;
    else if (opt == "--max-psnr") ok = psnr <= v;
    else if (opt == "--max-mean-abs") ok = mean_abs <= v;
    else ok = mean_abs >= v;   // --min-mean-abs
    if (!ok) {
      std::fprintf(stderr, "png_compare: FAIL %s %g\n", opt.c_str(), v);
      fail = 1;
    }
  }
  return fail;
}
