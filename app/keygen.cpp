// knotmark keygen -o KEYFILE: a new random secret key, in a file only its owner can read.
#include <iostream>

#include "cli.h"
#include "knotmark/key.h"
#include "terminal.h"

namespace knotmark::app {

void add_keygen(CLI::App& app, Runner& run) {
  struct Options {
    std::string out;
    bool force = false;
    bool json = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("keygen", "Create a new secret key file (mode 0600)");
  cmd->add_option("-o,--output", options->out, "Key file to create")->required();
  cmd->add_flag("--force", options->force, "Replace an existing key file");
  cmd->add_flag("--json", options->json, "Print the result as JSON");
  cmd->footer(exit_codes_help);
  cmd->callback([options, &run] {
    run = [options] {
      const SecretKey key = generate_key();
      if (auto written = write_key_file(options->out, key, options->force); !written)
        return report_error(written.error(), options->json);
      if (options->json)
        print_json({{"ok", true}, {"key_file", options->out}, {"key_id", key_id(key)}});
      else
        std::cout << "wrote " << visible(options->out) << " (key id " << key_id(key) << ")\n";
      return int(exit_ok);
    };
  });
}

}  // namespace knotmark::app
