// A STEP file read once (its text and its shape), the record of what both can mark, and the
// text released and restored around a marking attempt.
#include "step/load.h"

#include <sodium.h>

#include <utility>

#include "brep/occt_guard.h"
#include "brep/record_extras.h"
#include "step/input_check.h"

namespace knotmark {
namespace step {

namespace fs = std::filesystem;

std::string hex_hash(std::string_view bytes) {
  unsigned char digest[32];
  crypto_generichash(digest, sizeof digest, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                     nullptr, 0);
  static const char digits[] = "0123456789abcdef";
  std::string out;
  for (unsigned char b : digest) out += {digits[b >> 4], digits[b & 15]};
  return out;
}

namespace {

CoverFingerprint fingerprint_of(const CoverRecord& record) {
  std::vector<Fingerprint> prints;
  prints.reserve(record.primitives.size());
  for (const PrimitiveRecord& p : record.primitives) prints.push_back(p.fingerprint);
  return cover_fingerprint(prints);
}

// What the face prints of the record take from the file: each face's surface entity #id.
void name_face_entities(Loaded& l, const std::vector<TopoDS_Face>& faces) {
  std::vector<FacePrint>& prints = *l.model.survey.record.faces;
  for (std::size_t i = 0; i < faces.size(); ++i)
    if (const int* id = l.read.face_surface_id.Seek(topology_key(faces[i]))) prints[i].entity = std::uint64_t(*id);
}

}  // namespace

void release_text(Loaded& l) {
  // Moved out and destroyed: a move assignment from an empty file would keep the text's buffer
  // (libstdc++'s std::string keeps its capacity when the source is short).
  { const Part21File released = std::move(l.file); }
  l.file = Part21File{};
  l.refs = References(l.file);  // of the empty file: no referrers
  l.text_released = true;
}

Result<void> restore_text(Loaded& l, const fs::path& path) {
  if (!l.text_released) return {};
  auto bytes = read_bytes(path);
  if (!bytes) return Unexpected(bytes.error());
  if (hex_hash(*bytes) != l.hash) return fail(Errc::io_error, path.string() + ": changed while it was being marked");
  auto file = scan(std::move(*bytes));
  if (!file) return fail(file.error().code, path.string() + ": " + file.error().message);
  l.file = std::move(*file);
  l.refs = References(l.file);
  l.text_released = false;
  return {};
}

Result<Loaded> load(const fs::path& path, const OffsetCode& code, bool xde) {
  auto file = scan_input(path, InputUse::cover);
  if (!file) return Unexpected(file.error());
  std::string hash = hex_hash(file->bytes());
  auto read = read_checked_step(path, xde);
  if (!read) return Unexpected(read.error());
  return occt::guarded("surveying the model", [&]() -> Result<Loaded> {
    auto model = brep::discover(read->shape, code);
    if (!model) return Unexpected(model.error());
    References refs(*file);
    Loaded l{std::move(*file), std::move(refs), std::move(*read), std::move(*model), {}, std::move(hash)};
    keep_spliceable(l);
    brep::note_unmarked_nets(l.read.shape, l.model.survey.record);
    name_face_entities(l, brep::note_face_prints(l.read.shape, l.model));
    // The entity maps served the three steps above; nothing reads them after the load.
    l.read.face_surface_id.Clear();
    l.read.edge_curve_id.Clear();
    return l;
  });
}

Cover cover_of(const Loaded& l, const fs::path& path, const MarkSettings& settings) {
  Cover cover{l.model.survey.record, fingerprint_of(l.model.survey.record), path.filename().string(), l.hash};
  cover.record.settings = settings;
  return cover;
}

}  // namespace step

Result<std::string> file_hash(const std::filesystem::path& path) {
  auto bytes = step::read_bytes(path);
  if (!bytes) return Unexpected(bytes.error());
  return step::hex_hash(*bytes);
}

Result<Cover> read_cover(const std::filesystem::path& path, const MarkOptions& options) {
  if (auto ok = validate(options.settings); !ok) return Unexpected(ok.error());
  auto loaded = step::load(path, options.settings.offset_code());
  if (!loaded) return Unexpected(loaded.error());
  return step::cover_of(*loaded, path, options.settings);
}

}  // namespace knotmark
