// libFuzzer target over the checks that run before OCCT reads a file (check_input): any bytes
// that scan must be checked without a crash, a sanitizer report or a hang, and the cover check is
// the stricter one (what it accepts, the suspect check accepts too).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "step/input_check.h"
#include "step/part21.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace knotmark::step;
  auto file = scan(std::string(reinterpret_cast<const char*>(data), size));
  if (!file) return 0;
  const auto cover = check_input(*file, InputUse::cover);
  const auto suspect = check_input(*file, InputUse::suspect);
  const char* broken = nullptr;
  if (cover && !suspect) broken = "a cover accepted as a cover is refused as a suspect";
  for (const auto* r : {&cover, &suspect})
    if (!*r && ((*r).error().code != knotmark::Errc::parse_error || (*r).error().message.find('#') == std::string::npos))
      broken = "a refusal that is no parse_error naming an entity";
  if (broken) {
    std::fprintf(stderr, "invariant broken: %s\n", broken);
    std::abort();
  }
  return 0;
}
