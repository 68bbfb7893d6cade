// SpeechChannel (speech_channel.h).
#include "speech_channel.h"

#include <cstdio>
#include <iostream>
#include <thread>

#include "facet/text.h"

namespace facet::samples {

bool make_utterance(const Avatar& avatar, const std::string& text, const std::string& language, Utterance* out,
                    std::string* problem) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    *problem = "the text is empty";
    return false;
  }
  const char* voice = language == "cmn" ? text::kVoiceMandarin : text::kVoiceEnglish;
  text::Speech speech;
  const format::Error err = text::speak(text, voice, &speech);
  if (!err.ok()) {
    *problem = "espeak-ng could not speak the text: " + err.to_string();
    return false;
  }
  if (speech.phonemes.empty()) {
    *problem = "espeak-ng produced no phonemes for the text";
    return false;
  }
  Utterance u;
  const Error perr = plan_trajectory(avatar, speech.phonemes, {}, &u.trajectory);
  if (!perr.ok()) {
    *problem = "planning failed: " + perr.message;
    return false;
  }
  u.text = text;
  u.wav = text::encode_wav(speech.samples, speech.sample_rate_hz);
  u.duration_s = speech.duration_s();
  *out = std::move(u);
  return true;
}

void SpeechChannel::listen_to_stdin() {
  std::thread([avatar = &avatar_, language = language_, shared = shared_]() {
    std::string line;
    while (std::getline(std::cin, line)) {
      if (line == "/quit") {
        std::lock_guard<std::mutex> lock(shared->mutex);
        shared->quit = true;
        return;
      }
      std::string lang = language, text = line;
      if (text.rfind("cmn:", 0) == 0) lang = "cmn", text = text.substr(4);
      else if (text.rfind("en:", 0) == 0) lang = "en", text = text.substr(3);
      const size_t first = text.find_first_not_of(" \t");
      text = first == std::string::npos ? std::string() : text.substr(first);
      Utterance u;
      std::string problem;
      if (!make_utterance(*avatar, text, lang, &u, &problem)) {
        std::fprintf(stderr, "facet-view: %s\n", problem.c_str());
        continue;
      }
      std::lock_guard<std::mutex> lock(shared->mutex);
      shared->ready.push_back(std::move(u));
    }
  }).detach();
}

bool SpeechChannel::quit_requested() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->quit && shared_->ready.empty();
}

std::optional<Utterance> SpeechChannel::take() {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  if (shared_->ready.empty()) return std::nullopt;
  Utterance u = std::move(shared_->ready.front());
  shared_->ready.erase(shared_->ready.begin());
  return u;
}

}  // namespace facet::samples
