// knotmark verify SUSPECT (--original COVER | --registry DB) --key KEY: a provenance report.
#include <iostream>

#include "cli.h"
#include "find_mark.h"
#include "terminal.h"

namespace knotmark::app {

namespace {

/// Faces listed one per line in the human report before "... and N more".
constexpr std::size_t faces_listed = 20;

nlohmann::json optional_index(const std::optional<std::size_t>& i) {
  return i ? nlohmann::json(*i) : nlohmann::json(nullptr);
}
nlohmann::json optional_entity(std::uint64_t id) { return id ? nlohmann::json(id) : nlohmann::json(nullptr); }

nlohmann::json faces_json(const GeometryComparison& g) {
  if (!g.faces_compared)
    return {{"available", false}, {"reason", "the cover record predates face prints; register the cover again"}};
  nlohmann::json list = nlohmann::json::array();
  for (const FaceComparison& f : g.face_list) {
    if (f.verdict == FaceVerdict::identical) continue;
    list.push_back({{"face", optional_index(f.cover_face)},
                    {"suspect_face", optional_index(f.suspect_face)},
                    {"kind", to_string(f.kind)},
                    {"verdict", to_string(f.verdict)},
                    {"cover_entity", optional_entity(f.cover_entity)},
                    {"suspect_entity", optional_entity(f.suspect_entity)},
                    {"why", f.why}});
  }
  return {{"available", true},
          {"identical", g.faces.identical},
          {"reparameterized", g.faces.reparameterized},
          {"modified", g.faces.modified},
          {"missing", g.faces.missing},
          {"added", g.faces.added},
          {"non_identical", list}};
}

nlohmann::json registration_json(const GeometryComparison& g) {
  if (!g.registration) return nullptr;
  const Registration& r = *g.registration;
  return {{"scale", r.scale}, {"angle_deg", r.angle_deg}, {"axis", r.axis}, {"translation", r.translation}};
}

void print_registration(const GeometryComparison& g) {
  if (!g.registration) return;
  const Registration& r = *g.registration;
  std::cout << "similarity: the suspect is the cover moved and rescaled (scale " << r.scale << ", rotation "
            << r.angle_deg << " deg about (" << r.axis[0] << ", " << r.axis[1] << ", " << r.axis[2]
            << "), translation (" << r.translation[0] << ", " << r.translation[1] << ", " << r.translation[2]
            << ")); faces compared after undoing it\n";
}

void print_faces(const GeometryComparison& g) {
  if (!g.faces_compared) {
    std::cout << "faces: per-face verdicts unavailable (the cover record predates face prints; "
                 "register the cover again)\n";
    return;
  }
  const FaceCounts& n = g.faces;
  std::cout << "faces: " << n.identical << " identical, " << n.reparameterized << " reparameterized only, "
            << n.modified << " modified, " << n.missing << " missing, " << n.added << " added\n";
  std::size_t shown = 0, problems = n.modified + n.missing + n.added;
  for (const FaceComparison& f : g.face_list) {
    const bool problem = f.verdict == FaceVerdict::modified || f.verdict == FaceVerdict::missing ||
                         f.verdict == FaceVerdict::added;
    if (!problem || shown++ >= faces_listed) continue;
    std::cout << "  " << to_string(f.verdict) << ": ";
    if (f.cover_face) std::cout << "cover face " << *f.cover_face;
    else std::cout << "suspect face " << *f.suspect_face;
    std::cout << " (" << to_string(f.kind);
    if (f.cover_entity) std::cout << ", cover #" << f.cover_entity;
    if (f.suspect_entity) std::cout << ", suspect #" << f.suspect_entity;
    std::cout << ")";
    if (!f.why.empty()) std::cout << ": " << visible(f.why);
    std::cout << '\n';
  }
  if (problems > faces_listed) std::cout << "  ... and " << problems - faces_listed << " more\n";
}

}  // namespace

void add_verify(CLI::App& app, Runner& run) {
  struct Options {
    std::string suspect;
    CoverSource source;
    MarkFlags mark;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("verify", "Report whether a STEP file carries a valid mark and "
                                               "whether its geometry is the original's, face by face");
  cmd->add_option("suspect", o->suspect, "STEP file to verify")->required();
  add_cover_source(*cmd, o->source);
  add_mark_flags(*cmd, o->mark, false);
  cmd->footer(std::string(
                  "Every face of the cover is judged: identical, reparameterized only (the mark's Moebius\n"
                  "maps), modified (a face at the same place whose geometry differs), missing; suspect faces\n"
                  "that the cover lacks are added. B-spline primitives (surfaces and edge curves) are judged\n"
                  "the same way by control net. Values are compared within 1e-5 of the model size (reals\n"
                  "rounded by a re-export); a suspect moved or rescaled as a whole is registered onto the\n"
                  "cover first, and the similarity is reported (\"similarity\" in --json, else null).\n"
                  "Verdicts: 0 marked copy with the original geometry (every face identical or\n"
                  "reparameterized only); 4 no valid mark under this key; 5 a valid mark but geometry that\n"
                  "differs from the original (a face or primitive modified, missing or added).\n") +
              exit_codes_help);
  cmd->callback([o, &run] {
    run = [o] {
      const bool json = o->mark.json;
      auto found = find_mark(o->suspect, o->source, o->mark);
      if (!found) return report_error(found.error(), json);
      auto geometry = compare_geometry(found->suspect, found->cover);
      if (!geometry) return report_error(geometry.error(), json);

      const bool marked = found->extraction.has_value();
      const bool same = geometry->same_geometry();
      const int code = !marked ? exit_no_mark : same ? exit_ok : exit_verification_failed;
      std::string verdict = !marked ? "NO VALID MARK under this key"
                            : same  ? "MARKED COPY of " + found->cover.source_name + ", geometry identical"
                                    : "MARKED, but the geometry DIFFERS from " + found->cover.source_name;
      if (marked && found->mark && !found->mark->recipient.empty()) verdict += " (recipient '" + found->mark->recipient + "')";
      if (json) {
        nlohmann::json doc = {{"ok", code == exit_ok},
                              {"verdict", !marked ? "no_valid_mark" : same ? "marked_identical" : "marked_modified"},
                              {"cover", found->cover.source_name},
                              {"valid_mark", marked},
                              {"recipient", marked && found->mark ? nlohmann::json(found->mark->recipient) : nlohmann::json(nullptr)},
                              {"primitives", {{"identical", geometry->identical},
                                              {"reparameterized", geometry->reparameterized},
                                              {"modified", geometry->modified},
                                              {"missing", geometry->missing},
                                              {"added", geometry->added}}},
                              {"faces", faces_json(*geometry)},
                              {"similarity", registration_json(*geometry)},
                              {"settings", settings_json(*found)}};
        if (!marked) doc["reason"] = found->why_not.message;
        print_json(doc);
      } else {
        print_registration(*geometry);
        print_faces(*geometry);
        std::cout << "B-spline primitives: " << geometry->identical << " identical, " << geometry->reparameterized
                  << " reparameterized only, " << geometry->modified << " modified, " << geometry->missing
                  << " missing, " << geometry->added << " added\n";
        if (!marked) std::cout << "mark: " << visible(found->why_not.message) << '\n';
        std::cout << "verdict: " << visible(verdict) << '\n';
      }
      return code;
    };
  });
}

}  // namespace knotmark::app
