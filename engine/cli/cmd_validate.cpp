#include <iostream>
#include <memory>

#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"

namespace gmdem::cli {

namespace {
struct ValidateArgs {
    std::string job_file;
    std::string schema_dir;
    std::size_t max_particles = io::JobLimits{}.max_particles;
};
}  // namespace

void add_validate_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<ValidateArgs>();
    auto* cmd = app.add_subcommand(
        "validate",
        "Check a job: schema, semantic checks, parameter set. Prints \"ok\", or one line per "
        "error \"POINTER: message\" and exits 2");
    cmd->add_option("job", args->job_file, "job file (JSON)")->required();
    cmd->add_option(
        "--schema-dir", args->schema_dir,
        "folder of *.schema.json and parameter-sets/ (default: $GMDEM_SCHEMA_DIR or the installed one)");
    cmd->add_option("--max-particles", args->max_particles,
                    "refuse specimens estimated above this many spheres")
        ->check(CLI::PositiveNumber);
    cmd->callback([args, &exit_code] {
        InputOptions options;
        options.schema_dir = args->schema_dir;
        options.limits.max_particles = args->max_particles;
        const PreparedJob prepared = prepare_job(args->job_file, options);
        exit_code = prepared.exit_code;
        if (prepared.exit_code == kExitOk) {
            std::cout << "ok\n";
        } else if (!prepared.failure.empty()) {
            print_input_errors(args->job_file, prepared);
        } else {
            for (const auto& e : prepared.errors) std::cout << io::format_error(e) << "\n";
        }
    });
}

}  // namespace gmdem::cli
