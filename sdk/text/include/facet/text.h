// facet/text.h — the text front-end: a sentence in, the speech audio and its phonemes with their
// times out, from espeak-ng (libespeak-ng).
//
// The runtime plans a talking-head trajectory from the timed phonemes (facet/alignment.h types);
// the synthetic subject of the exporter speaks with the same function, so its timing is real speech
// timing. Phoneme symbols are espeak-ng 1.51's mnemonics as its phoneme events name them (English
// "h", "@", "l", "oU"; Mandarin "n", "i", "X", "Au", "tS;", "iE"), every pause becomes "sil".
//
//   facet::text::Speech speech;
//   facet::format::Error err = facet::text::speak("Hello world.", "en", &speech);
//   if (err.ok())
//     for (const facet::TimedPhoneme& p : speech.phonemes) use(p.symbol, p.start_s, p.end_s);
//   // speech.samples: int16 mono PCM at speech.sample_rate_hz
//
// Voices: "en" (English) and "cmn-latn-pinyin" (Mandarin; accepts Han characters or tone-numbered
// pinyin such as "ni3 hao3"); any other espeak-ng voice name is passed through.
//
// Thread safety: espeak-ng keeps global state, so calls are serialized by an internal mutex; any
// thread may call, concurrent calls wait for each other.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facet/alignment.h"
#include "facet/format/error.h"

namespace facet::text {

constexpr const char* kVoiceEnglish = "en";
constexpr const char* kVoiceMandarin = "cmn-latn-pinyin";

struct SpeakOptions {
  int rate_wpm = 160;        // espeak-ng speaking rate, words per minute (80..450)
  int pitch = 50;            // espeak-ng base pitch 0..100
  double lead_silence_s = 0.2;   // silence added before the speech (a "sil" interval)
  double tail_silence_s = 0.2;   // silence added after it
};

// The result of speak(): audio and its phonemes on the same clock (seconds from the first sample).
struct Speech {
  std::vector<TimedPhoneme> phonemes;   // contiguous from 0 to duration_s(), sorted, "sil" pauses
  std::vector<int16_t> samples;         // mono PCM
  uint32_t sample_rate_hz = 0;          // espeak-ng's rate (22050 Hz)
  double duration_s() const {
    return sample_rate_hz ? static_cast<double>(samples.size()) / sample_rate_hz : 0.0;
  }
};

// Speaks `utf8_text` with `voice`. Phoneme intervals come from espeak-ng's phoneme events
// (audio_position, ms): each phoneme runs from its event to the next phoneme's event; events that
// share one position (espeak-ng emits some zero-length phonemes) split the interval up to the next
// distinct position equally; consecutive pauses merge into one "sil". Errors: kInvalidArgument
// (empty text), kIoError (espeak-ng data not found / initialization failed), kInvalidValue (unknown
// voice), kInternal (synthesis failed).
format::Error speak(const std::string& utf8_text, const std::string& voice, Speech* out,
                    const SpeakOptions& options = SpeakOptions{});

// Writes a 16-bit PCM mono RIFF/WAVE file image (44-byte header + samples, little endian).
std::vector<uint8_t> encode_wav(const std::vector<int16_t>& samples, uint32_t sample_rate_hz);

}  // namespace facet::text
