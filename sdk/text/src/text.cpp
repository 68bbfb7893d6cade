// The espeak-ng text front-end (facet/text.h).
#include "facet/text.h"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cstring>
#include <mutex>

namespace facet::text {
namespace {

using format::Error;
using format::ErrorCode;

struct Event {
  int position_ms;
  std::string name;
};

// espeak-ng's callback has no per-call context besides user_data of each event; the mutex below
// makes these file-level collectors safe.
struct Collector {
  std::vector<int16_t> samples;
  std::vector<Event> events;
};
Collector* g_collector = nullptr;
std::mutex g_mutex;
int g_sample_rate = 0;   // > 0 once initialized, < 0 when initialization failed

int synth_callback(short* wav, int count, espeak_EVENT* events) {
  if (!g_collector) return 1;
  if (wav && count > 0) g_collector->samples.insert(g_collector->samples.end(), wav, wav + count);
  for (espeak_EVENT* e = events; e && e->type != espeakEVENT_LIST_TERMINATED; ++e) {
    if (e->type != espeakEVENT_PHONEME) continue;
    char name[9] = {};
    std::memcpy(name, e->id.string, 8);
    // A voice that meets words of another language switches voices for them and names the switch
    // as a phoneme event "(en)", "(cmn)": a marker, not a sound; the words' phonemes follow it.
    if (name[0] == '(') continue;
    g_collector->events.push_back(Event{e->audio_position, name});
  }
  return 0;
}

bool is_pause(const std::string& name) { return name.empty() || name[0] == '_'; }

}  // namespace

format::Error speak(const std::string& utf8_text, const std::string& voice, Speech* out,
                    const SpeakOptions& options) {
  *out = Speech{};
  if (utf8_text.empty()) return Error::make(ErrorCode::kInvalidArgument, "empty text");
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_sample_rate == 0) {
    const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                                       espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
    g_sample_rate = rate > 0 ? rate : -1;
    if (rate > 0) espeak_SetSynthCallback(synth_callback);
  }
  if (g_sample_rate < 0)
    return Error::make(ErrorCode::kIoError, "espeak-ng initialization failed (espeak-ng-data not found?)");
  if (espeak_SetVoiceByName(voice.c_str()) != EE_OK)
    return Error::make(ErrorCode::kInvalidValue, "unknown espeak-ng voice '" + voice + "'");
  espeak_SetParameter(espeakRATE, std::clamp(options.rate_wpm, 80, 450), 0);
  espeak_SetParameter(espeakPITCH, std::clamp(options.pitch, 0, 100), 0);

  Collector collector;
  g_collector = &collector;
  const espeak_ERROR err = espeak_Synth(utf8_text.c_str(), utf8_text.size() + 1, 0, POS_CHARACTER, 0,
                                        espeakCHARS_UTF8, nullptr, nullptr);
  espeak_Synchronize();
  g_collector = nullptr;
  if (err != EE_OK) return Error::make(ErrorCode::kInternal, "espeak-ng synthesis failed");

  const uint32_t rate = static_cast<uint32_t>(g_sample_rate);
  const size_t lead = static_cast<size_t>(std::max(0.0, options.lead_silence_s) * rate + 0.5);
  const size_t tail = static_cast<size_t>(std::max(0.0, options.tail_silence_s) * rate + 0.5);
  out->sample_rate_hz = rate;
  out->samples.assign(lead, 0);
  out->samples.insert(out->samples.end(), collector.samples.begin(), collector.samples.end());
  out->samples.insert(out->samples.end(), tail, 0);
  const double speech_s = static_cast<double>(collector.samples.size()) / rate;
  const double lead_s = static_cast<double>(lead) / rate;
  const double total_s = out->duration_s();

  std::vector<Event>& ev = collector.events;
  std::stable_sort(ev.begin(), ev.end(),
                   [](const Event& a, const Event& b) { return a.position_ms < b.position_ms; });
  std::vector<TimedPhoneme> raw;
  for (size_t i = 0; i < ev.size();) {
    size_t j = i;
    while (j < ev.size() && ev[j].position_ms == ev[i].position_ms) ++j;
    const double t0 = ev[i].position_ms * 1e-3;
    const double t1 = j < ev.size() ? ev[j].position_ms * 1e-3 : speech_s;
    const double step = (std::max(t1, t0) - t0) / static_cast<double>(j - i);
    for (size_t k = i; k < j; ++k) {
      TimedPhoneme p;
      p.symbol = is_pause(ev[k].name) ? kSilenceSymbol : ev[k].name;
      p.start_s = lead_s + t0 + step * static_cast<double>(k - i);
      p.end_s = p.start_s + step;
      raw.push_back(std::move(p));
    }
    i = j;
  }
  // Contiguous list from 0 to total_s, pauses merged, zero-length intervals dropped.
  std::vector<TimedPhoneme>& phones = out->phonemes;
  auto append = [&phones](const std::string& symbol, double s, double e) {
    if (e <= s + 1e-9) return;
    if (!phones.empty() && phones.back().symbol == kSilenceSymbol && symbol == kSilenceSymbol) {
      phones.back().end_s = e;
      return;
    }
    phones.push_back(TimedPhoneme{symbol, s, e});
  };
  double t = 0;
  for (const TimedPhoneme& p : raw) {
    if (p.start_s > t) append(kSilenceSymbol, t, p.start_s);
    append(p.symbol, std::max(t, p.start_s), p.end_s);
    t = std::max(t, p.end_s);
  }
  if (total_s > t) append(kSilenceSymbol, t, total_s);
  return Error{};
}

std::vector<uint8_t> encode_wav(const std::vector<int16_t>& samples, uint32_t sample_rate_hz) {
  std::vector<uint8_t> b;
  b.reserve(44 + samples.size() * 2);
  auto u32 = [&b](uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
  };
  auto u16 = [&b](uint16_t v) {
    b.push_back(static_cast<uint8_t>(v));
    b.push_back(static_cast<uint8_t>(v >> 8));
  };
  const uint32_t data_bytes = static_cast<uint32_t>(samples.size() * 2);
  b.insert(b.end(), {'R', 'I', 'F', 'F'});
  u32(36 + data_bytes);
  b.insert(b.end(), {'W', 'A', 'V', 'E', 'f', 'm', 't', ' '});
  u32(16);
  u16(1);   // PCM
  u16(1);   // mono
  u32(sample_rate_hz);
  u32(sample_rate_hz * 2);
  u16(2);
  u16(16);
  b.insert(b.end(), {'d', 'a', 't', 'a'});
  u32(data_bytes);
  for (int16_t s : samples) u16(static_cast<uint16_t>(s));
  return b;
}

}  // namespace facet::text
