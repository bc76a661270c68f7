// Every shipped example job (schemas/examples/*.json) yields a specimen through build_specimen, and the
// cheap estimate is close to the built count.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/specimen/build.hpp"

namespace gs = gmdem::specimen;

TEST(SpecimenExamples, EveryExampleJobBuilds) {
    const std::filesystem::path dir = std::filesystem::path(GMDEM_SOURCE_DIR) / "schemas" / "examples";
    ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
    int built = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".json") continue;
        std::ifstream in(entry.path());
        const auto job = nlohmann::json::parse(in);
        const std::string kind = job.at("kind").get<std::string>();
        if (kind != "tensile" && kind != "puncture") continue;
        SCOPED_TRACE(entry.path().filename().string());
        const auto s = gs::build_specimen(kind, job.at("specimen"));
        const auto estimate = gs::estimate_particle_count(kind, job.at("specimen"));
        EXPECT_GT(s.size(), 0u);
        EXPECT_NEAR(static_cast<double>(estimate), static_cast<double>(s.size()), 0.1 * s.size());
        EXPECT_EQ(s.size(), s.x.size());
        EXPECT_EQ(s.size(), s.tag.size());
        EXPECT_EQ(s.size(), s.layer.size());
        EXPECT_EQ(s.size(), s.radius.size());
        EXPECT_EQ(s.bond_i.size(), s.bond_j.size());
        if (kind == "tensile") {
            EXPECT_FALSE(s.gauge_mark_a.empty());
            EXPECT_GT(s.grip_separation, 0);
        } else {
            EXPECT_GT(s.opening_radius, 0);
        }
        std::printf("%-36s %-18s %7zu spheres\n", entry.path().filename().string().c_str(), s.shape.c_str(),
                    s.size());
        ++built;
    }
    EXPECT_GE(built, 4);
}
