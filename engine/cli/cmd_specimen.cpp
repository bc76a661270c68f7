#include <algorithm>
#include <iostream>
#include <memory>

#include "engine/cli/commands.hpp"
#include "engine/cli/job_input.hpp"
#include "engine/io/semantic_checks.hpp"

#if __has_include("engine/specimen/build.hpp")
#include "engine/specimen/build.hpp"
#define GMDEM_CLI_HAVE_BUILD_SPECIMEN 1
#else
#define GMDEM_CLI_HAVE_BUILD_SPECIMEN 0
#endif

namespace gmdem::cli {

namespace {

struct SpecimenArgs {
    std::string job_file;
    std::string schema_dir;
    std::size_t max_particles = io::JobLimits{}.max_particles;
};

#if GMDEM_CLI_HAVE_BUILD_SPECIMEN
nlohmann::json describe(const specimen::Specimen& s, const nlohmann::json& job) {
    using specimen::Tag;
    auto count = [&](Tag t) { return static_cast<std::size_t>(std::count(s.tag.begin(), s.tag.end(), t)); };
    constexpr double mm = 1e3;
    nlohmann::json out = {
        {"shape", s.shape},
        {"particles", s.size()},
        {"bonds", s.bonds()},
        {"layers", s.layers},
        {"free", count(Tag::Free)},
        {"grip_fixed", count(Tag::GripFixed)},
        {"grip_moving", count(Tag::GripMoving)},
        {"clamped", count(Tag::Clamped)},
        {"gauge_mark_spheres", s.gauge_mark_a.size() + s.gauge_mark_b.size()},
        {"sphere_diameter_mm", s.sphere_diameter * mm},
        {"nominal_thickness_mm", s.nominal_thickness * mm},
        {"lattice_angle_deg", s.lattice_angle_rad * 180.0 / 3.14159265358979323846},
        {"mean_bonds_per_sphere",
         s.size() ? 2.0 * static_cast<double>(s.bonds()) / static_cast<double>(s.size()) : 0.0},
        {"estimated_particles", io::estimate_job_particles(job)},
    };
    if (job.value("kind", "") == "tensile") {
        out["narrow_width_mm"] = s.narrow_width * mm;
        out["gauge_length_mm"] = s.gauge_length * mm;
        out["gauge_mark_separation_mm"] = s.gauge_mark_separation * mm;
        out["grip_separation_mm"] = s.grip_separation * mm;
    } else {
        out["opening_diameter_mm"] = 2.0 * s.opening_radius * mm;
    }
    if (s.size() > 0) {
        auto range = [&](const std::vector<double>& v) {
            const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
            return nlohmann::json::array({*lo * mm, *hi * mm});
        };
        out["extent_mm"] = {{"x", range(s.x)}, {"y", range(s.y)}, {"z", range(s.z)}};
    }
    return out;
}
#endif

}  // namespace

void add_specimen_command(CLI::App& app, int& exit_code) {
    auto args = std::make_shared<SpecimenArgs>();
    auto* cmd =
        app.add_subcommand("specimen", "Build a job's specimen and print its counts and geometry as JSON");
    cmd->add_option("job", args->job_file, "job file (JSON)")->required();
    cmd->add_option("--schema-dir", args->schema_dir,
                    "folder of *.schema.json (default: $GMDEM_SCHEMA_DIR or the installed one)");
    cmd->add_option("--max-particles", args->max_particles,
                    "refuse specimens estimated above this many spheres")
        ->check(CLI::PositiveNumber);
    cmd->callback([args, &exit_code] {
        InputOptions options;
        options.schema_dir = args->schema_dir;
        options.limits.max_particles = args->max_particles;
        options.resolve = false;  // geometry only
        const PreparedJob prepared = prepare_job(args->job_file, options);
        if (prepared.exit_code != kExitOk) {
            print_input_errors(args->job_file, prepared);
            exit_code = prepared.exit_code;
            return;
        }
#if GMDEM_CLI_HAVE_BUILD_SPECIMEN
        try {
            const auto s =
                specimen::build_specimen(prepared.job["kind"].get<std::string>(), prepared.job["specimen"]);
            std::cout << describe(s, prepared.job).dump(2) << "\n";
            exit_code = kExitOk;
        } catch (const std::invalid_argument& e) {
            std::cerr << args->job_file << ": /specimen: " << e.what() << "\n";
            exit_code = kExitBadInput;
        } catch (const std::exception& e) {
            std::cerr << args->job_file << ": building the specimen failed: " << e.what() << "\n";
            exit_code = kExitJobFailed;
        }
#else
        std::cerr << "gmdem: this build has no specimen builder (engine/specimen/build.hpp)\n";
        exit_code = kExitJobFailed;
#endif
    });
}

}  // namespace gmdem::cli
