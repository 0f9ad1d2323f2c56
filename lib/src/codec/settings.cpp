// One check for a mark's settings: each layer's own check of the part it uses.
#include "knotmark/settings.h"

namespace knotmark {

Result<void> validate(const MarkSettings& settings) {
  if (auto code = settings.offset_code().offset(0); !code) return Unexpected(code.error());
  // Zero slots: only the parameters are checked, no table is built.
  if (auto params = capacity(0, settings.codec_params()); !params) return Unexpected(params.error());
  return {};
}

}  // namespace knotmark
