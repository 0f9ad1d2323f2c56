// knotmark inspect FILE: what a STEP file holds and how much it can carry.
#include <iostream>

#include "cli.h"
#include "options.h"
#include "terminal.h"

namespace knotmark::app {

void add_inspect(CLI::App& app, Runner& run) {
  struct Options {
    std::string file;
    int bits = 8;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("inspect", "Show a STEP file's structure, slots and capacity");
  cmd->add_option("file", o->file, "STEP file")->required();
  cmd->add_option("--bits", o->bits, "Bits per slot, L")->check(CLI::Range(1, 16))->capture_default_str();
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->footer(exit_codes_help);
  cmd->callback([o, &run] {
    run = [o] {
      MarkOptions options;
      options.settings.bits = o->bits;
      auto info = inspect_file(o->file, options);
      if (!info) return report_error(info.error(), o->json);
      const Capacity& c = info->capacity;
      if (o->json) {
        print_json({{"ok", true},
                    {"file", o->file},
                    {"schema", info->schema},
                    {"originating_system", info->originating_system},
                    {"preprocessor", info->preprocessor},
                    {"length_unit", info->length_unit},
                    {"bytes", info->bytes},
                    {"instances", info->instances},
                    {"products", info->products},
                    {"assembly_usages", info->assembly_usages},
                    {"faces", info->faces},
                    {"edges", info->edges},
                    {"faces_by_surface", info->faces_by_surface},
                    {"slots", {{"surface_directions", info->surface_slots}, {"curves", info->curve_slots}}},
                    {"skipped", info->skipped_by_reason},
                    {"capacity", {{"bits_per_slot", c.symbol_bits},
                                  {"max_payload_bytes", c.max_payload},
                                  {"erasures_survived", c.erasures_survived},
                                  {"errors_survived", c.errors_survived},
                                  {"max_payload_any_redundancy", c.max_payload_any}}}});
        return int(exit_ok);
      }
      std::cout << visible(o->file) << '\n'
                << "  schema            " << visible(info->schema) << '\n'
                << "  written by        " << visible(info->originating_system)
                << (info->preprocessor.empty() ? "" : " / " + visible(info->preprocessor)) << '\n'
                << "  length unit       " << visible(info->length_unit) << '\n'
                << "  size              " << info->bytes << " bytes, " << info->instances << " instances\n"
                << "  products          " << info->products << ", assembly usages " << info->assembly_usages << '\n'
                << "  faces             " << info->faces << ':';
      for (const auto& [kind, n] : info->faces_by_surface) std::cout << ' ' << visible(kind) << ' ' << n;
      std::cout << "\n  edges             " << info->edges << '\n'
                << "  slots             " << info->surface_slots + info->curve_slots << " ("
                << info->surface_slots << " surface directions, " << info->curve_slots << " curves)\n"
                << "  skipped           ";
      if (info->skipped_by_reason.empty()) std::cout << "none";
      for (const auto& [why, n] : info->skipped_by_reason) std::cout << visible(why) << ' ' << n << "; ";
      std::cout << "\n  capacity          ";
      if (c.max_payload == 0)
        std::cout << "none at this robustness (longest at any robustness: " << c.max_payload_any << " bytes)\n";
      else
        std::cout << c.max_payload << "-byte message, surviving " << c.erasures_survived << " lost or "
                  << c.errors_survived << " wrong slots\n";
      return int(exit_ok);
    };
  });
}

}  // namespace knotmark::app
