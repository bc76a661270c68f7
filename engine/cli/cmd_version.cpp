#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"
#include "engine/version.hpp"

namespace gmdem::cli {

void add_version_command(CLI::App& app, int& exit_code) {
    auto* cmd = app.add_subcommand("version", "Print the engine version");
    cmd->callback([&exit_code] {
        std::cout << "gmdem " << gmdem::engine_version() << "\n";
        exit_code = kExitOk;
    });
}

}  // namespace gmdem::cli
