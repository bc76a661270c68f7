#include "engine/cli/job_input.hpp"

#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/io/parameter_resolution.hpp"

namespace gmdem::cli {

PreparedJob prepare_job(const std::filesystem::path& job_file, const InputOptions& options) {
    PreparedJob out;
    std::string text;
    {
        std::error_code ec;
        if (std::filesystem::is_directory(job_file, ec)) {
            out.exit_code = kExitUnreadable;
            out.failure = "is a directory, not a job file";
            return out;
        }
        std::ifstream in(job_file, std::ios::binary);
        if (!in) {
            out.exit_code = kExitUnreadable;
            out.failure = "cannot be opened (missing or not readable)";
            return out;
        }
        std::ostringstream buf;
        buf << in.rdbuf();
        if (in.bad()) {
            out.exit_code = kExitUnreadable;
            out.failure = "cannot be read";
            return out;
        }
        text = buf.str();
    }
    try {
        out.job = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        out.exit_code = kExitBadInput;
        std::string what = e.what();
        if (const auto p = what.find("parse error"); p != std::string::npos) what = what.substr(p);
        out.errors.push_back({"", "not valid JSON: " + what});
        return out;
    }

    const std::filesystem::path schema_dir =
        options.schema_dir.empty() ? io::default_schema_dir() : options.schema_dir;
    std::optional<io::SchemaRegistry> registry;
    try {
        registry = io::SchemaRegistry::load(schema_dir);
    } catch (const std::exception& e) {
        out.exit_code = kExitUnreadable;
        out.failure_is_the_file = false;
        out.failure =
            std::string("cannot load the schemas: ") + e.what() + " (set --schema-dir or GMDEM_SCHEMA_DIR)";
        return out;
    }
    if (!registry->has("job")) {
        out.exit_code = kExitUnreadable;
        out.failure_is_the_file = false;
        out.failure = "schema directory " + schema_dir.string() + " has no job.schema.json";
        return out;
    }

    out.errors = registry->validate("job", out.job);
    if (out.errors.empty()) out.errors = io::semantic_check_job(out.job, options.limits);
    // Sweep and calibration jobs carry their children's parameters inside them (resolved child by child).
    const bool has_own_parameters = out.job.is_object() && out.job.contains("parameters");
    if (out.errors.empty() && options.resolve && has_own_parameters) {
        auto lookup = io::directory_parameter_sets(schema_dir / "parameter-sets", &*registry);
        auto resolved = io::resolve_job_parameters(out.job, lookup, &*registry);
        out.errors = std::move(resolved.errors);
        if (out.errors.empty()) out.job = std::move(resolved.job);
    }
    if (!out.errors.empty()) out.exit_code = kExitBadInput;
    return out;
}

void print_input_errors(const std::string& file_label, const PreparedJob& prepared) {
    if (!prepared.failure.empty())
        std::cerr << (prepared.failure_is_the_file ? file_label : std::string("gmdem")) << ": "
                  << prepared.failure << "\n";
    for (const auto& e : prepared.errors) std::cerr << file_label << ": " << io::format_error(e) << "\n";
}

}  // namespace gmdem::cli
