// knotmark extract SUSPECT (--original COVER | --registry DB) --key KEY: prints the message.
#include <iostream>

#include "cli.h"
#include "find_mark.h"
#include "payload.h"
#include "terminal.h"

namespace knotmark::app {

nlohmann::json evidence_json(const Extraction& extraction) {
  nlohmann::json slots = nlohmann::json::array();
  for (std::size_t i = 0; i < extraction.evidence.size(); ++i) {
    const SlotEvidence& e = extraction.evidence[i];
    const SlotRead read = i < extraction.decoded.slots.size() ? extraction.decoded.slots[i] : SlotRead::erased;
    slots.push_back({{"slot", i},
                     {"read", read == SlotRead::ok ? "ok" : read == SlotRead::corrected ? "corrected" : "erased"},
                     {"symbol", e.symbol ? nlohmann::json(*e.symbol) : nlohmann::json(nullptr)},
                     {"erasure", e.erasure},
                     {"offset_rel", e.offset_rel}});
  }
  return slots;
}

void add_extract(CLI::App& app, Runner& run) {
  struct Options {
    std::string suspect;
    CoverSource source;
    MarkFlags mark;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("extract", "Read the message hidden in a STEP file");
  cmd->add_option("suspect", o->suspect, "STEP file to read the mark from")->required();
  add_cover_source(*cmd, o->source);
  add_mark_flags(*cmd, o->mark, false);
  cmd->footer(std::string("Prints the message on stdout (as text, or hex when it is not UTF-8).\n") + exit_codes_help);
  cmd->callback([o, &run] {
    run = [o] {
      const bool json = o->mark.json;
      auto found = find_mark(o->suspect, o->source, o->mark, SuspectUse::extract);
      if (!found) return report_error(found.error(), json);
      if (!found->extraction) return report_error(found->why_not, json);

      const Decoded& decoded = found->extraction->decoded;
      const bool text = printable_utf8(decoded.payload);
      const std::string message = text ? std::string(decoded.payload.begin(), decoded.payload.end())
                                       : hex(decoded.payload.data(), decoded.payload.size());
      if (json) {
        print_json({{"ok", true},
                    {"message", message},
                    {"message_hex", hex(decoded.payload.data(), decoded.payload.size())},
                    {"encoding", text ? "text" : "hex"},
                    {"recipient", found->mark ? nlohmann::json(found->mark->recipient) : nlohmann::json(nullptr)},
                    {"cover", found->cover.source_name},
                    {"slots", decoded.slots.size()},
                    {"erasures", decoded.erasures},
                    {"corrected", decoded.corrected},
                    {"settings", settings_json(*found)},
                    {"evidence", evidence_json(*found->extraction)}});
      } else {
        std::cout << visible(message) << '\n';
        std::cerr << "knotmark: " << decoded.slots.size() << " slots, " << decoded.erasures << " erased, "
                  << decoded.corrected << " corrected"
                  << (found->mark && !found->mark->recipient.empty() ? ", recipient '" + visible(found->mark->recipient) + "'" : std::string()) << '\n';
      }
      return int(exit_ok);
    };
  });
}

}  // namespace knotmark::app
