// Where facet-talk's frames go: an H.264 + AAC mp4 made by the ffmpeg program (frames piped to it
// as raw RGB), or a folder of numbered PNG files.
//
//   std::unique_ptr<facet::samples::FrameSink> sink;
//   std::string problem;
//   sink = facet::samples::open_mp4_sink("clip.mp4", 640, 480, 25.0, "clip.wav", &problem);
//   if (!sink) { std::fprintf(stderr, "%s\n", problem.c_str()); return 1; }
//   for (...) if (!sink->write(rgb.data(), &problem)) ...;
//   if (!sink->finish(&problem)) ...;
//
// Not thread-safe: one thread feeds a sink.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace facet::samples {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Appends one frame: width * height * 3 bytes of 8-bit sRGB, top row first.
  virtual bool write(const uint8_t* rgb, std::string* problem) = 0;
  // Completes the output (waits for ffmpeg). After it the sink takes no more frames.
  virtual bool finish(std::string* problem) = 0;
};

// Full path of `program` found on $PATH (executable), or "" when there is none.
std::string find_program(const std::string& program);

// Starts `ffmpeg` writing `mp4_path`: video from the pipe (rgb24, width x height, fps), audio from
// `wav_path`, libx264 + yuv420p and AAC. width and height must be even (yuv420p). Returns null and
// sets *problem when ffmpeg is missing or does not start.
std::unique_ptr<FrameSink> open_mp4_sink(const std::string& mp4_path, uint32_t width_px,
                                         uint32_t height_px, double fps,
                                         const std::string& wav_path, std::string* problem);

// Creates `folder` (and missing parents) and writes frame_00000.png, frame_00001.png, ...
std::unique_ptr<FrameSink> open_png_folder_sink(const std::string& folder, uint32_t width_px,
                                                uint32_t height_px, std::string* problem);

// Creates the missing folders above the file `path` (as open_png_folder_sink does for its folder),
// so that an mp4 and a folder of frames may both be written into folders that do not exist yet.
// False with *problem ("cannot create folder ...") on failure.
bool make_parent_folders(const std::string& path, std::string* problem);

// Writes bytes to a file (binary). False with *problem on failure.
bool write_file(const std::string& path, const uint8_t* data, size_t size, std::string* problem);

}  // namespace facet::samples
