// Internal: speaking the sentences of a corpus reproducibly.
//
// espeak-ng 1.51 keeps synthesis state from one call to the next inside a process (the same text
// gives slightly different samples, and sample counts, on the second call), so a corpus spoken
// in-process would depend on what was spoken before. speak_fresh() therefore speaks every sentence
// in a child process that starts from the state of this process (fork), which has not used espeak-ng
// unless the application did: the results come back through a pipe. Where fork is not available or
// fails, it speaks in-process.
#pragma once

#include <string>
#include <vector>

#include "facet/format/error.h"
#include "facet/text.h"

namespace facet::exporter::synth {

// Speaks texts[i] with voice and options[i] into (*out)[i]. `progress`: print "spoke i/n" on stderr.
format::Error speak_fresh(const std::vector<std::string>& texts, const std::string& voice,
                          const std::vector<text::SpeakOptions>& options, bool progress,
                          std::vector<text::Speech>* out);

}  // namespace facet::exporter::synth
