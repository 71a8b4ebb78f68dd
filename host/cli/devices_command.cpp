// emovae devices: the Vulkan devices the loader sees, and which one a run would choose.
#include <cstdio>

#include "compute/context.h"
#include "host/cli/commands.h"

namespace emovae::cli {

void add_devices_command(CLI::App& app) {
  auto* command = app.add_subcommand("devices", "List the Vulkan devices, the one chosen by default, its memory and limits");
  auto device = std::make_shared<std::string>();
  command->add_option("--device", *device, "show which device this index or name selects");
  command->callback([device] {
    for (const auto& d : compute::Context::list_devices())
      std::printf("%u: %s (%s), driver %s\n", d.index, d.name.c_str(), d.type.c_str(), d.driver.c_str());
    compute::Context chosen({*device});
    const auto& limits = chosen.properties().limits;
    std::printf("chosen: %u: %s\n%s", chosen.info().index, chosen.info().name.c_str(), chosen.describe_memory().c_str());
    std::printf("  limits: %u invocations per workgroup, storage bindings up to %u MiB, texel buffers up to %u M texels, "
                "timestamps %s\n",
                limits.maxComputeWorkGroupInvocations, limits.maxStorageBufferRange >> 20,
                limits.maxTexelBufferElements >> 20,
                chosen.timestamp_valid_bits() ? (std::to_string(chosen.timestamp_valid_bits()) + " bits").c_str() : "none");
  });
}

}  // namespace emovae::cli
