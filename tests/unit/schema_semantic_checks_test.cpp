// semantic_check_job: what the schema cannot say, each error naming the field.
#include "engine/io/semantic_checks.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace {

using gmdem::io::JobLimits;
using gmdem::io::semantic_check_job;
using gmdem::io::ValidationError;
using nlohmann::json;

const std::filesystem::path kSchemas = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas";

json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    return json::parse(in);
}

std::string dump(const std::vector<ValidationError>& errors) {
    std::string s;
    for (const auto& e : errors) s += gmdem::io::format_error(e) + "\n";
    return s;
}

bool has_error(const std::vector<ValidationError>& errors, const std::string& pointer,
               const std::string& fragment) {
    for (const auto& e : errors)
        if (e.pointer == pointer && e.message.find(fragment) != std::string::npos) return true;
    return false;
}

json small_tensile() {
    return read_json(kSchemas / "examples" / "tensile-small.json");
}
json small_puncture() {
    return read_json(kSchemas / "examples" / "puncture-small.json");
}

TEST(SemanticChecks, EveryExamplePasses) {
    for (const auto& entry : std::filesystem::directory_iterator(kSchemas / "examples")) {
        if (entry.path().extension() != ".json") continue;
        const auto errors = semantic_check_job(read_json(entry.path()), JobLimits{});
        EXPECT_TRUE(errors.empty()) << entry.path() << "\n" << dump(errors);
    }
}

TEST(SemanticChecks, PaperCountsAreEstimatedClosely) {
    // The paper: 28,564 / 171,384 spheres (tensile block) and 25,198 / 151,188 (puncture disc).
    const struct {
        const char* file;
        double paper;
    } cases[] = {{"paper-block-tensile-1layer.json", 28564},
                 {"paper-block-tensile-6layer.json", 171384},
                 {"paper-puncture-1layer.json", 25198},
                 {"paper-puncture-6layer.json", 151188}};
    for (const auto& c : cases) {
        const double n =
            static_cast<double>(gmdem::io::estimate_job_particles(read_json(kSchemas / "examples" / c.file)));
        EXPECT_NEAR(n / c.paper, 1.0, 0.05) << c.file << ": " << n;
    }
}

TEST(SemanticChecks, OverTheSphereLimit) {
    json j = small_tensile();
    JobLimits limits;
    limits.max_particles = 100;
    const auto errors = semantic_check_job(j, limits);
    EXPECT_TRUE(has_error(errors, "/specimen", "over the limit of 100")) << dump(errors);

    j = read_json(kSchemas / "examples" / "paper-tensile-6layer.json");
    j["specimen"]["layers"] = 64;
    j["specimen"]["scale"] = 3;
    EXPECT_TRUE(
        has_error(semantic_check_job(j, JobLimits{}), "/specimen", "spheres, over the limit of 2000000"));
}

TEST(SemanticChecks, ProbeWiderThanTheOpening) {
    json j = small_puncture();  // scale 0.2: the opening is 9 mm
    j["probe"]["diameter_mm"] = 10;
    const auto errors = semantic_check_job(j, JobLimits{});
    EXPECT_TRUE(has_error(errors, "/probe/diameter_mm", "narrower than the opening")) << dump(errors);
}

TEST(SemanticChecks, OpeningNotSmallerThanTheDisc) {
    json j = small_puncture();
    j["specimen"]["opening_diameter_mm"] = 60;
    // Reported by the specimen builder's input checks or by the semantic check: either names the field.
    EXPECT_TRUE(
        has_error(semantic_check_job(j, JobLimits{}), "/specimen/opening_diameter_mm", "smaller than"))
        << dump(semantic_check_job(j, JobLimits{}));
}

TEST(SemanticChecks, ChamferWiderThanTheProbeRadius) {
    json j = small_puncture();
    j["probe"]["chamfer_mm"] = 1.0;  // probe 1.6 mm
    EXPECT_TRUE(has_error(semantic_check_job(j, JobLimits{}), "/probe/chamfer_mm", "probe radius"));
}

TEST(SemanticChecks, SnapshotsBeyondTheStop) {
    json j = small_tensile();  // max_strain 0.3
    j["numerics"]["snapshot_strains"] = {0.06, 0.5};
    auto errors = semantic_check_job(j, JobLimits{});
    ASSERT_EQ(errors.size(), 1u) << dump(errors);
    EXPECT_EQ(errors[0].pointer, "/numerics/snapshot_strains/1");

    j = small_puncture();  // max_displacement_mm 8
    j["numerics"]["snapshot_displacements_mm"] = {9.0};
    errors = semantic_check_job(j, JobLimits{});
    EXPECT_TRUE(
        has_error(errors, "/numerics/snapshot_displacements_mm/0", "beyond loading.max_displacement_mm"));
}

TEST(SemanticChecks, StopFractionOutOfRange) {
    json j = small_tensile();
    j["loading"]["stop_force_fraction"] = 1.5;
    EXPECT_TRUE(has_error(semantic_check_job(j, JobLimits{}), "/loading/stop_force_fraction", "[0, 1)"));
}

TEST(SemanticChecks, ShapeKindMismatch) {
    json j = small_tensile();
    j["specimen"] = {{"shape", "astm-d4833-disc"}};
    EXPECT_TRUE(has_error(semantic_check_job(j, JobLimits{}), "/specimen/shape", "is a puncture shape"));
    j = small_puncture();
    j["specimen"]["shape"] = "rectangle";
    EXPECT_TRUE(has_error(semantic_check_job(j, JobLimits{}), "/specimen/shape", "is a tensile shape"));
}

TEST(SemanticChecks, RectangleOnlyKeys) {
    json j = read_json(kSchemas / "examples" / "paper-tensile-1layer.json");
    j["specimen"]["width_mm"] = 5;
    EXPECT_TRUE(
        has_error(semantic_check_job(j, JobLimits{}), "/specimen/width_mm", "only the rectangle shape"));
}

TEST(SemanticChecks, GripZonesLongerThanTheStrip) {
    json j = small_tensile();  // 12 mm long
    j["specimen"]["grip_length_mm"] = 6;
    j["specimen"]["grip_length_modeled_mm"] = 1;
    EXPECT_TRUE(has_error(semantic_check_job(j, JobLimits{}), "/specimen/grip_length_mm", ""))
        << dump(semantic_check_job(j, JobLimits{}));
}

TEST(SemanticChecks, OtherKindsPassThrough) {
    EXPECT_TRUE(semantic_check_job(json{{"kind", "sweep"}}, JobLimits{}).empty());
}

}  // namespace
