// gmdem_synthetic_datasets DIR [--families]: writes the synthetic datasets the discrepancy tests use (one
// per hidden effect, the null case, two effects together, and grip slack outside the vocabulary) as
// DIR/NAME.json, and a discrepancy job on the reduced strip for each as DIR/NAME.job.json, so `gmdem
// discrepancy` can be run on them by hand (tests/validate/discrepancy_table.py prints the table
// docs/discrepancy.md quotes). With --families, instead one dataset per family of hdpe_families.hpp and
// hidden effect, or rate and temperature together (seed 42; docs/discrepancy.md, "End to end on the three
// families"); with --seeds N as well, N datasets of each (seeds 1 to N, NAME-sSEED), for
// tests/validate/discrepancy_power.py. Each family dataset has DIR/NAME.truth.json beside it: every
// condition's noise-free peak factor relative to the reference condition, and the sizes those project onto
// the extensions' forms (tests/synthetic/projected_size.hpp).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "tests/synthetic/hdpe_families.hpp"
#include "tests/synthetic/projected_size.hpp"
#include "tests/synthetic/reduced_strip.hpp"
#include "tests/synthetic/synthetic_hdpe.hpp"

namespace {

// The lab programme (hdpe_families.hpp) on the reduced strip (reduced_strip.hpp).
int write_families(const std::filesystem::path& dir, int seeds) {
    using namespace gmdem::testing::families;
    const nlohmann::json strip = gmdem::testing::small_strip_template();
    const std::pair<Family, const char*> families[] = {{Family::EyringNecking, "eyring"},
                                                       {Family::CowperSymondsVoce, "voce"},
                                                       {Family::JohnsonCookRambergOsgood, "jc"}};
    const std::pair<const char*, Effects> cases[] = {
        {"null", {}},
        {"temp", {.temperature_per_C = -0.008}},
        {"xmd", {.xmd = -0.10}},
        {"rate", {.rate_per_decade = 0.05}},
        {"ratetemp", {.rate_per_decade = 0.05, .temperature_per_C = -0.008}},
        {"rate2", {.rate_per_decade = 0.02}}};
    int n = 0;
    for (const auto& [family, fname] : families)
        for (const auto& [cname, effects] : cases) {
            // Rate cases on 7 speeds over three decades; 2 %/decade on 9 over four, the shortest programme
            // whose slope a test can resolve in 90 % of datasets (docs/discrepancy.md, "Detection power").
            const std::string c = cname;
            const std::vector<double> speeds =
                c == "rate2"            ? std::vector<double>{0.5, 1.6, 5, 16, 50, 160, 500, 1600, 5000}
                : c.starts_with("rate") ? std::vector<double>{0.5, 2, 5, 20, 50, 200, 500}
                                        : std::vector<double>{5, 50, 500};
            const Design d{.conditions = lab_programme(speeds), .replicates = 3};
            for (int k = 1; k <= std::max(seeds, 1); ++k) {
                const unsigned seed = seeds > 0 ? static_cast<unsigned>(k) : 42u;
                nlohmann::json ds = generate(family, effects, d, seed).dataset;
                std::string name = std::string("family-") + fname + "-" + cname;
                if (seeds > 0) name += "-s" + std::to_string(seed);
                ds["name"] = name;
                std::ofstream(dir / (name + ".json")) << ds.dump(1) << "\n";
                const nlohmann::json job = {{"kind", "discrepancy"},
                                            {"label", "generator family, reduced strip: " + name},
                                            {"dataset", {{"inline", ds}}},
                                            {"tensile", strip}};
                std::ofstream(dir / (name + ".job.json")) << job.dump(1) << "\n";
                // The noise-free peak factor of each condition, for the size a kept effect should recover.
                nlohmann::json truth = {{"family", fname}, {"conditions", nlohmann::json::array()}};
                for (const Condition& c : d.conditions)
                    truth["conditions"].push_back({{"speed_mm_min", c.speed_mm_min},
                                                   {"temperature_C", c.temperature_C},
                                                   {"direction", c.direction},
                                                   {"peak_factor", condition_factor(family, effects, c)}});
                const auto factor = [&](const Condition& c) { return condition_factor(family, effects, c); };
                for (const auto& [effect, parameter] :
                     {std::pair{"rate_dependence", "rate_exponent"},
                      std::pair{"temperature_dependence", "temperature_coefficient_per_C"},
                      std::pair{"anisotropy", "anisotropy"}})
                    truth["projected_sizes"][effect] = {
                        {"parameter", parameter}, {"value", projected_size(effect, factor, d.conditions)}};
                std::ofstream(dir / (name + ".truth.json")) << truth.dump(1) << "\n";
                ++n;
            }
        }
    std::cout << "wrote " << n << " datasets and jobs in " << dir << "\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    using gmdem::testing::SyntheticCondition;
    using gmdem::testing::SyntheticHdpe;
    const bool families = argc >= 3 && std::string(argv[2]) == "--families";
    const bool seeded = argc == 5 && families && std::string(argv[3]) == "--seeds";
    if (argc < 2 || (argc == 3 && !families) || argc == 4 || (argc == 5 && !seeded) || argc > 5) {
        std::cerr << "usage: gmdem_synthetic_datasets DIR [--families [--seeds N]]\n";
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    if (families) return write_families(dir, seeded ? std::stoi(argv[4]) : 0);
    const std::vector<SyntheticCondition> speeds = {{5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}};
    std::vector<SyntheticCondition> directions;
    for (const char* d : {"MD", "XMD"})
        for (double v : {5.0, 50.0, 500.0}) directions.push_back({v, 23, d, 3});
    const std::vector<SyntheticCondition> temperatures = {
        {50, 0, "MD", 3}, {50, 23, "MD", 3}, {50, 40, "MD", 3}, {50, 60, "MD", 3}};
    struct Case {
        const char* name;
        SyntheticHdpe h;
        std::vector<SyntheticCondition> c;
    };
    std::vector<Case> cases;
    cases.push_back({"synthetic-null", {}, speeds});
    {
        SyntheticHdpe h;
        h.rate_exponent = 0.06;
        cases.push_back({"synthetic-rate", h, speeds});
    }
    {
        SyntheticHdpe h;
        h.temperature_coefficient_per_C = -0.008;
        cases.push_back({"synthetic-temperature", h, temperatures});
    }
    {
        SyntheticHdpe h;
        h.xmd_ratio = 0.85;
        cases.push_back({"synthetic-anisotropy", h, directions});
    }
    {
        SyntheticHdpe h;
        h.pre_yield_exponent = 3;
        cases.push_back({"synthetic-pre-yield", h, speeds});
    }
    {
        SyntheticHdpe h;
        h.drawing = true;
        cases.push_back({"synthetic-drawing", h, speeds});
    }
    {
        SyntheticHdpe h;
        h.drawing = true;
        h.yield_drop = 0.25;
        cases.push_back({"synthetic-yield-drop", h, speeds});
    }
    {
        SyntheticHdpe h;
        h.rate_exponent = 0.06;
        h.pre_yield_exponent = 3;
        cases.push_back({"synthetic-rate-and-pre-yield", h, speeds});
    }
    {
        SyntheticHdpe h;
        h.rate_exponent = 0.04;
        h.temperature_coefficient_per_C = -0.008;
        cases.push_back(
            {"synthetic-rate-and-temperature",
             h,
             {{5, 23, "MD", 3}, {50, 23, "MD", 3}, {500, 23, "MD", 3}, {50, 0, "MD", 3}, {50, 60, "MD", 3}}});
    }
    {
        SyntheticHdpe h;
        h.toe_strain = 0.02;
        cases.push_back({"synthetic-grip-slack", h, speeds});
    }
    const nlohmann::json strip = nlohmann::json::parse(R"({
      "specimen": {"shape": "rectangle", "sphere_diameter_mm": 0.3, "layers": 1, "width_mm": 3, "length_mm": 8,
                   "grip_length_mm": 1},
      "loading": {"method": "dynamic", "numerical_speed_mm_s": 2000, "stop_force_fraction": 0.1,
                  "max_strain": 0.3}})");
    for (const auto& c : cases) {
        const nlohmann::json d = gmdem::testing::synthetic_dataset(c.h, c.c, c.name);
        std::ofstream(dir / (std::string(c.name) + ".json")) << d.dump(1) << "\n";
        const nlohmann::json job = {{"kind", "discrepancy"},
                                    {"label", std::string("synthetic data, reduced strip: ") + c.name},
                                    {"dataset", d},
                                    {"tensile", strip}};
        std::ofstream(dir / (std::string(c.name) + ".job.json")) << job.dump(1) << "\n";
    }
    std::cout << "wrote " << cases.size() << " datasets and jobs in " << dir << "\n";
    return 0;
}
