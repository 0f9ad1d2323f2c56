// knotmark embed IN -o OUT --key KEY (--message TEXT | --message-hex HEX): marks a STEP file.
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "knotmark/registry.h"
#include "options.h"
#include "payload.h"
#include "terminal.h"

namespace knotmark::app {

namespace {
std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}
}  // namespace

void add_embed(CLI::App& app, Runner& run) {
  struct Options {
    std::string in, out, message, message_hex, recipient, registry, mode = "splice";
    bool verify_reread = false, in_place = false;
    MarkFlags mark;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("embed", "Hide a message in a STEP file's B-spline parameterization");
  cmd->add_option("input", o->in, "STEP file to mark (never modified)")->required();
  cmd->add_option("-o,--output", o->out, "Marked STEP file to write")->required();
  auto* text = cmd->add_option("--message", o->message, "Message text (1-255 bytes)");
  auto* hex_message = cmd->add_option("--message-hex", o->message_hex, "Message as hex digits");
  text->excludes(hex_message);
  cmd->add_option("--recipient", o->recipient, "Who receives this copy (stored in the registry)");
  cmd->add_option("--registry", o->registry, "Registry database to record the cover and the mark in");
  cmd->add_option("--mode", o->mode, "splice: rewrite only the changed instances (default); "
                                     "reexport: write the whole model again through XDE")
      ->check(CLI::IsMember({"splice", "reexport"}));
  cmd->add_flag("--verify-reread", o->verify_reread, "Re-read the written file with OCCT and extract from it");
  cmd->add_flag("--in-place", o->in_place, "Allow OUTPUT to be INPUT (replaced atomically)");
  add_mark_flags(*cmd, o->mark, true);
  cmd->footer(exit_codes_help);
  cmd->callback([o, &run] {
    run = [o] {
      const bool json = o->mark.json;
      auto payload = message_bytes(o->message, o->message_hex);
      if (!payload) return report_error(payload.error(), json);
      auto options = mark_options(o->mark);
      if (!options) return report_error(options.error(), json);
      options->mode = o->mode == "reexport" ? MarkOptions::Mode::reexport : MarkOptions::Mode::splice;
      options->verify_reread = o->verify_reread;
      options->replace_in_place = o->in_place;
      auto key = load_key(o->mark);
      if (!key) return report_error(key.error(), json);
      options->protected_files.push_back({o->mark.key_file, "key file"});
      std::optional<Registry> registry;
      if (!o->registry.empty()) {
        auto opened = Registry::open(o->registry);
        if (!opened) return report_error(opened.error(), json);
        registry.emplace(std::move(*opened));
      }

      auto summary = registry ? embed_file(o->in, o->out, *payload, *key, *registry, o->recipient, *options)
                              : embed_file(o->in, o->out, *payload, *key, *options);
      if (!summary) return report_error(summary.error(), json);
      const std::int64_t mark_id = summary->mark_id;

      const double redundancy = summary->slots ? double(summary->robustness.erasures_survived) / double(summary->slots) : 0;
      if (json) {
        print_json({{"ok", true},
                    {"input", o->in},
                    {"output", o->out},
                    {"slots", summary->slots},
                    {"payload_bytes", payload->size()},
                    {"erasures_survived", summary->robustness.erasures_survived},
                    {"errors_survived", summary->robustness.errors_survived},
                    {"redundancy", redundancy},
                    {"slots_unmarked", summary->slots_unmarked},
                    {"unmarked_reasons", summary->unmarked_reasons},
                    {"max_deviation_rel", summary->check.max_deviation_rel},
                    {"area_drift_rel", summary->check.area_drift_rel},
                    {"volume_drift_rel", summary->check.volume_drift_rel},
                    {"valid", summary->check.valid},
                    {"instances_rewritten", summary->instances_rewritten},
                    {"instances_appended", summary->instances_appended},
                    {"bytes_in", summary->bytes_in},
                    {"bytes_out", summary->bytes_out},
                    {"output_hash", summary->output_hash},
                    {"reread_verified", summary->reread_verified},
                    {"cover_fingerprint", hex(summary->cover.fingerprint.data(), summary->cover.fingerprint.size())},
                    {"key_id", key_id(*key)},
                    {"registry_mark_id", mark_id}});
      } else {
        std::cout << "marked " << visible(o->in) << " -> " << visible(o->out) << '\n'
                  << "  slots used        " << summary->slots << " (" << payload->size() << "-byte message)\n"
                  << "  redundancy        survives " << summary->robustness.erasures_survived
                  << " lost slots (" << int(redundancy * 100 + 0.5) << " %) or "
                  << summary->robustness.errors_survived << " wrong ones\n"
                  << (summary->slots_unmarked == 0 ? std::string()
                                                    : "  left unmarked     " + std::to_string(summary->slots_unmarked) +
                                                          " slots (read as erasures, counted above): " +
                                                          visible(join(summary->unmarked_reasons, "; ")) + "\n")
                  << "  max deviation     " << summary->check.max_deviation_rel << " of the model size\n"
                  << "  area, volume      drift " << summary->check.area_drift_rel << ", "
                  << summary->check.volume_drift_rel << "; B-rep "
                  << (summary->check.valid ? "valid" : "INVALID") << '\n'
                  << "  instances         " << (o->mode == "reexport" ? std::string("whole model re-exported through XDE")
                                                : std::to_string(summary->instances_rewritten) + " rewritten, " +
                                                      std::to_string(summary->instances_appended) + " appended") << '\n'
                  << "  bytes             " << summary->bytes_in << " -> " << summary->bytes_out << '\n';
        if (o->verify_reread) std::cout << "  re-read check     passed\n";
        if (registry) std::cout << "  registry          mark " << mark_id << " for '" << visible(o->recipient) << "'\n";
      }
      return int(exit_ok);
    };
  });
}

}  // namespace knotmark::app
