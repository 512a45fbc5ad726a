// libFuzzer harness: the campaign file parser on arbitrary TOML text. A CampaignError is the
// expected answer to bad input; anything else escaping (another exception, a crash, a sanitizer
// report, a hang) is a finding. An accepted campaign must hold what parse_campaign promises.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "app/study/campaign/campaign_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const couette::app::Campaign c = couette::app::parse_campaign(text, "fuzz.toml");
    if (c.chains.empty() || c.name.empty() || c.out.empty()) std::abort();
    for (const auto& ch : c.chains) {
      if (ch.V.empty() || ch.scene.empty()) std::abort();
      for (std::size_t k = 0; k < ch.V.size(); ++k) {
        if (!(ch.V[k] > 0) || (k > 0 && !(ch.V[k] < ch.V[k - 1]))) std::abort();
        (void)couette::app::run_folder(ch.V[k]);
      }
      (void)couette::app::chain_scene_path(c, ch);
    }
  } catch (const couette::app::CampaignError&) {}
  return 0;
}
