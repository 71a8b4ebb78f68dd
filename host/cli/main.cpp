// emovae: the command-line entry point. Each subcommand lives in its own file under host/cli/.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "host/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"emovae: emotional motion style transfer with a VAE on Vulkan (and an Eigen reference)"};
  app.set_version_flag("--version", std::string("emovae ") + EMOVAE_VERSION);
  app.require_subcommand(1);
  emovae::cli::add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "emovae: %s\n", e.what());
    return 1;
  }
  return 0;
}
