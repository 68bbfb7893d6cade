// What the viewer says: sentences (typed on stdin, or given with --text) spoken by espeak-ng
// through facet::text and planned into a trajectory by the SDK, ready to play.
//
//   facet::samples::SpeechChannel speech(avatar, "en");
//   speech.listen_to_stdin();                 // one utterance per line; "cmn: ni3 hao3" for Mandarin,
//                                             // "/quit" to close the viewer
//   if (auto u = speech.take()) play(*u);     // polled once per frame, never blocks
//
// The stdin reader runs on its own thread (speaking and planning happen there, the Avatar is
// shared read-only); take() hands finished utterances to the render thread.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "facet/facet.hpp"

namespace facet::samples {

struct Utterance {
  std::string text;
  Trajectory trajectory;
  std::vector<uint8_t> wav;   // RIFF/WAVE image of the speech audio
  double duration_s = 0;
};

// Speaks and plans one sentence. `language` is "en" or "cmn". False with a message on failure
// (empty text, espeak-ng missing, planning failed).
bool make_utterance(const Avatar& avatar, const std::string& text, const std::string& language, Utterance* out,
                    std::string* problem);

class SpeechChannel {
 public:
  SpeechChannel(const Avatar& avatar, std::string language) : avatar_(avatar), language_(std::move(language)) {}
  // Starts the stdin reader thread (detached; it ends with stdin).
  void listen_to_stdin();
  // The oldest finished utterance, if any.
  std::optional<Utterance> take();
  // True once stdin said "/quit" (after every utterance before it was handed out by take()).
  bool quit_requested() const;

 private:
  struct Shared {
    std::mutex mutex;
    std::vector<Utterance> ready;
    bool quit = false;
  };
  const Avatar& avatar_;
  std::string language_;
  std::shared_ptr<Shared> shared_ = std::make_shared<Shared>();
};

}  // namespace facet::samples
