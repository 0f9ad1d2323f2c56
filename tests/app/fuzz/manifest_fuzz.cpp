// libFuzzer entry point (clang -fsanitize=fuzzer); see run_fuzz.sh. Any bytes: the manifest parser
// returns rows or an error, and rows written back as CSV read back the same; the terminal escape
// of any bytes holds no control byte.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "manifest.h"
#include "terminal.h"

namespace {

using knotmark::app::ManifestRow;

std::string quoted(const std::string& field) {
  std::string out = "\"";
  for (char c : field) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + '"';
}

std::string written(const std::vector<ManifestRow>& rows) {
  std::string text = "input,output,message,recipient\r\n";
  for (const ManifestRow& r : rows)
    text += quoted(r.input) + ',' + quoted(r.output) + ',' + quoted(r.message) + ',' + quoted(r.recipient) + "\r\n";
  return text;
}

bool same_fields(const ManifestRow& a, const ManifestRow& b) {
  return a.input == b.input && a.output == b.output && a.message == b.message && a.recipient == b.recipient;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (auto rows = knotmark::app::parse_manifest(text)) {
    auto again = knotmark::app::parse_manifest(written(*rows));
    if (!again || again->size() != rows->size()) std::abort();
    for (std::size_t i = 0; i < rows->size(); ++i)
      if (!same_fields((*rows)[i], (*again)[i]) || (*rows)[i].row == 0) std::abort();
  }
  for (unsigned char c : knotmark::app::visible(text))
    if (c < 0x20 || c == 0x7f) std::abort();
  return 0;
}
