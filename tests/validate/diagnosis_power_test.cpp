// make validate: the discrepancy diagnosis's detection power and false alarms over many datasets of each
// generator family (tests/synthetic/diagnosis_power.hpp), printed as the table of docs/discrepancy.md
// ("Detection power"), with the bars that table states asserted.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/synthetic/diagnosis_power.hpp"

using namespace gmdem;
using namespace gmdem::testing;
using families::Family;

namespace {

struct Case {
    const char* name;
    families::Effects effects;
    const char* effect;  // the effect hidden, or nullptr
};

struct Variant {
    const char* name;
    families::Design design;
};

const Family kFamilies[] = {Family::EyringNecking, Family::CowperSymondsVoce,
                            Family::JohnsonCookRambergOsgood};
constexpr int kDatasets = 300;

}  // namespace

TEST(DiagnosisPower, OverThreeIndependentFamilies) {
    const analysis::SimulatedTest base = paper_model_strip_curve();
    const families::Design lab{.conditions = lab_programme(), .replicates = 3};
    const Case cases[] = {{"none", {}, nullptr},
                          {"rate 2 %/decade", {.rate_per_decade = 0.02}, "rate_dependence"},
                          {"rate 5 %/decade", {.rate_per_decade = 0.05}, "rate_dependence"},
                          {"temperature -0.5 %/C", {.temperature_per_C = -0.005}, "temperature_dependence"},
                          {"XMD 10 % weaker", {.xmd = -0.10}, "anisotropy"}};
    families::Design one = lab, summaries = lab, holes = lab, late = lab, wide = lab, widest = lab;
    one.replicates = 1;
    summaries.summary_only = true;
    holes.missing_fraction = 0.3;
    late.late_start_strain = 0.02;
    wide.conditions = lab_programme({0.5, 2, 5, 20, 50, 200, 500});
    // Half-decade steps over four decades: where a 2 %/decade effect is in reach of a test (E[z] 4.4).
    widest.conditions = lab_programme({0.5, 1.6, 5, 16, 50, 160, 500, 1600, 5000});
    const Variant variants[] = {{"3 replicates", lab},
                                {"1 replicate", one},
                                {"summaries only", summaries},
                                {"30 % of points missing", holes},
                                {"record starts at 2 % strain", late},
                                {"7 speeds, 0.5-500 mm/min", wide},
                                {"9 speeds, 0.5-5000 mm/min", widest}};
    const char* effects[] = {"rate_dependence", "temperature_dependence", "anisotropy"};
    std::printf(
        "| family | design | hidden | rate | rate, ideal test | temperature | XMD | interval holds (rate, "
        "T, XMD) |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (Family f : kFamilies)
        for (const Variant& v : variants)
            for (const Case& c : cases) {
                const Tally t = tally(f, c.effects, v.design, kDatasets, 1000, base);
                std::printf("| %s | %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f %.2f %.2f |\n",
                            families::family_name(f), v.name, c.name, t.share(effects[0]),
                            t.ideal_rate_share(), t.share(effects[1]), t.share(effects[2]),
                            double(t.rate_covered) / kDatasets, double(t.temperature_covered) / kDatasets,
                            double(t.direction_covered) / kDatasets);
                for (const char* e : effects) {
                    // False naming: at most 5 % per effect where the data do not hold it.
                    if (c.effect == nullptr || std::string(c.effect) != e) {
                        EXPECT_LE(t.share(e), 0.05) << families::family_name(f) << ", " << v.name << ", "
                                                    << c.name << ": " << e << " named";
                    }
                }
                // Power where the design can carry it: the temperature and direction effects of HDPE size
                // with 3 replicates; 5 %/decade of rate on 7 speeds (on the lab programme's 3 speeds the
                // standard error of the slope, 0.012 per decade, gives 0.84 by the t test's arithmetic).
                const bool replicated = v.design.replicates == 3;
                const bool rate = c.effect && std::string(c.effect) == "rate_dependence";
                const bool wide_rates = v.design.conditions.size() > lab.conditions.size();
                if (c.effect && replicated && !rate) {
                    EXPECT_GE(t.share(c.effect), 0.90)
                        << families::family_name(f) << ", " << v.name << ", " << c.name;
                }
                if (rate && replicated && c.effects.rate_per_decade >= 0.05) {
                    EXPECT_GE(t.share(c.effect), wide_rates ? 0.90 : 0.75)
                        << families::family_name(f) << ", " << v.name << ", " << c.name;
                }
                // 2 %/decade: named in 90 % of the datasets over four decades of speed, where the known-
                // scatter test can name it; on the lab's three speeds that test itself names it in under a
                // third, so no rule can (the bar is the data's, not the diagnosis's).
                if (rate && replicated && c.effects.rate_per_decade < 0.05) {
                    if (v.design.conditions.size() >= widest.conditions.size()) {
                        EXPECT_GE(t.share(c.effect), 0.90)
                            << families::family_name(f) << ", " << v.name << ", " << c.name;
                    }
                    if (v.design.conditions.size() == lab.conditions.size()) {
                        EXPECT_LE(t.ideal_rate_share(), 0.33) << families::family_name(f) << ", " << v.name;
                    }
                }
                // No rule names a rate effect much more often than the most powerful test of the same peaks
                // (more would be naming noise).
                EXPECT_LE(t.share("rate_dependence"), t.ideal_rate_share() + 0.05)
                    << families::family_name(f) << ", " << v.name << ", " << c.name;
                // The 95 % intervals hold the true size in at least 90 % of the datasets.
                if (replicated) {
                    EXPECT_GE(t.rate_covered, 0.9 * kDatasets)
                        << families::family_name(f) << ", " << v.name << ", " << c.name;
                    EXPECT_GE(t.temperature_covered, 0.9 * kDatasets)
                        << families::family_name(f) << ", " << v.name;
                    EXPECT_GE(t.direction_covered, 0.9 * kDatasets)
                        << families::family_name(f) << ", " << v.name;
                }
            }
}
