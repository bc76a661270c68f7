// ResultFileWriter: result.h5 follows the layout documented in engine/io/result_file.hpp.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/result_file.hpp"

namespace fs = std::filesystem;
using namespace gmdem::io;

namespace {

fs::path temp_dir() {
    const fs::path d = fs::path(GMDEM_BINARY_DIR) / "test-tmp" /
                       ("result_file_" + std::to_string(::getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// A small 2 x 2 sheet: 4 particles, 5 bonds (one broken).
Snapshot small_snapshot(double t, const std::string& label) {
    Snapshot s;
    s.time_s = t;
    s.strain = 0.06;
    s.displacement_m = 0.0024;
    s.x = {0, 1e-4, 0, 1e-4};
    s.y = {0, 0, 1e-4, 1e-4};
    s.z = {0, 0, 0, 5e-6};
    s.ux = {0, 1e-6, 0, 1e-6};
    s.uy = {0, 0, 0, 0};
    s.uz = {0, 0, 0, 5e-6};
    s.radius = {5e-5, 5e-5, 5e-5, 5e-5};
    s.tag = {1, 0, 0, 2};
    s.bond_i = {0, 0, 1, 2, 0};
    s.bond_j = {1, 2, 3, 3, 3};
    s.bond_normal_force_N = {1.5f, -0.5f, 2.0f, 0.25f, 0.0f};
    s.bond_shear_force_N = {0.1f, 0.2f, 0.3f, 0.4f, 0.0f};
    s.bond_broken = {0, 0, 0, 0, 1};
    s.label = label;
    return s;
}

CurveTable small_curve() {
    CurveTable c;
    c.columns = {"time_s", "displacement_mm", "force_N", "strain", "stiffness_N_per_m"};
    c.rows = {{0, 0, 0, 0, 1e3}, {0.001, 0.5, 10.5, 0.01, 2e3}, {0.002, 1.0, 20.25, 0.02, 3e3}};
    return c;
}

}  // namespace

TEST(ResultFile, UnitsComeFromTheColumnNameSuffix) {
    EXPECT_EQ(units_from_column_name("force_N"), "N");
    EXPECT_EQ(units_from_column_name("time_s"), "s");
    EXPECT_EQ(units_from_column_name("displacement_mm"), "mm");
    EXPECT_EQ(units_from_column_name("stress_MPa"), "MPa");
    EXPECT_EQ(units_from_column_name("strain"), "");
    EXPECT_EQ(units_from_column_name("bond_count"), "");
    EXPECT_EQ(units_from_column_name("stiffness_N_per_m"), "N/m");
    EXPECT_EQ(units_from_column_name("speed_mm_per_s"), "mm/s");
    EXPECT_EQ(units_from_column_name("density_kg_m3"), "kg/m3");
    EXPECT_EQ(units_from_column_name("broken_percent"), "%");
}

TEST(ResultFile, CurveTableFromRunOutcomeJson) {
    const nlohmann::json j = {{"columns", {"time_s", "force_N"}}, {"rows", {{0.0, 1.0}, {0.5, 2.0}}}};
    const CurveTable t = CurveTable::from_json(j);
    EXPECT_EQ(t.columns, (std::vector<std::string>{"time_s", "force_N"}));
    ASSERT_EQ(t.rows.size(), 2u);
    EXPECT_EQ(t.rows[1][1], 2.0);
    EXPECT_EQ(t.to_json(), j);
    EXPECT_THROW(CurveTable::from_json(nlohmann::json{{"columns", {"a"}}, {"rows", {{1, 2}}}}),
                 std::invalid_argument);
    EXPECT_THROW(CurveTable::from_json(nlohmann::json::array()), std::invalid_argument);
}

TEST(ResultFile, HasTheDocumentedLayout) {
    const fs::path dir = temp_dir();
    const fs::path h5 = dir / "result.h5";
    const nlohmann::json meta = {{"kind", "tensile"},
                                 {"job_id", 17},
                                 {"converged", true},
                                 {"nothing", nullptr},
                                 {"metrics", {{"peak_force_N", 21.5}, {"strain_at_peak", 0.12}}},
                                 {"snapshot_strains", {0.06, 0.1}}};
    {
        ResultFileWriter w(h5);
        w.write_attributes(meta);
        w.write_curve(small_curve());
        w.add_snapshot(small_snapshot(0.01, "strain 0.06"));
        w.add_snapshot(small_snapshot(0.02, "strain 0.10"));
        EXPECT_EQ(w.artifact_names(), (std::vector<std::string>{"result.h5", "result.xdmf"}));
        w.close();
        w.close();  // harmless
        EXPECT_THROW(w.add_snapshot(small_snapshot(0.03, "late")), std::logic_error);
    }
    EXPECT_TRUE(fs::exists(dir / "result.xdmf"));
    EXPECT_TRUE(check_result_file(h5).empty()) << nlohmann::json(check_result_file(h5)).dump(1);

    const H5File f = H5File::open_read_only(h5);
    // root
    EXPECT_EQ(f.read_string_attribute("/", "format"), "gmdem-result");
    EXPECT_EQ(f.read_integer_attribute("/", "format_version"), 1);
    EXPECT_FALSE(f.read_string_attribute("/", "engine_version").empty());
    EXPECT_EQ(nlohmann::json::parse(f.read_string_attribute("/", "summary_json")), meta);
    EXPECT_EQ(f.read_string_attribute("/", "kind"), "tensile");
    EXPECT_EQ(f.read_integer_attribute("/", "job_id"), 17);
    EXPECT_EQ(f.read_integer_attribute("/", "converged"), 1);
    EXPECT_DOUBLE_EQ(f.read_numeric_attribute("/", "metrics.peak_force_N"), 21.5);
    EXPECT_EQ(nlohmann::json::parse(f.read_string_attribute("/", "snapshot_strains")),
              meta["snapshot_strains"]);
    EXPECT_FALSE(f.has_attribute("/", "nothing"));
    EXPECT_EQ(f.list("/"), (std::vector<std::string>{"curve", "snapshots", "xdmf"}));

    // curve
    const CurveTable c = small_curve();
    EXPECT_EQ(nlohmann::json::parse(f.read_string_attribute("/curve", "columns")), nlohmann::json(c.columns));
    EXPECT_EQ(f.read_integer_attribute("/curve", "row_count"), 3);
    EXPECT_EQ(f.read_dataset<double>("/curve/force_N"), (std::vector<double>{0, 10.5, 20.25}));
    EXPECT_EQ(f.read_string_attribute("/curve/force_N", "units"), "N");
    EXPECT_EQ(f.read_string_attribute("/curve/displacement_mm", "units"), "mm");
    EXPECT_EQ(f.read_string_attribute("/curve/strain", "units"), "");
    EXPECT_EQ(f.read_string_attribute("/curve/stiffness_N_per_m", "units"), "N/m");
    const CurveTable back = read_curve(f);
    EXPECT_EQ(back.columns, c.columns);
    EXPECT_EQ(back.rows, c.rows);

    // snapshots
    EXPECT_EQ(f.list("/snapshots"), (std::vector<std::string>{"0000", "0001"}));
    EXPECT_EQ(f.read_integer_attribute("/snapshots", "count"), 2);
    const std::string g = "/snapshots/0001";
    EXPECT_EQ(f.list(g), (std::vector<std::string>{"bond_broken", "bond_normal_force_N", "bond_shear_force_N",
                                                   "bonds", "displacement", "positions", "radius", "tag"}));
    EXPECT_DOUBLE_EQ(f.read_numeric_attribute(g, "time_s"), 0.02);
    EXPECT_DOUBLE_EQ(f.read_numeric_attribute(g, "strain"), 0.06);
    EXPECT_DOUBLE_EQ(f.read_numeric_attribute(g, "displacement_m"), 0.0024);
    EXPECT_EQ(f.read_string_attribute(g, "label"), "strain 0.10");
    EXPECT_EQ(f.read_integer_attribute(g, "particle_count"), 4);
    EXPECT_EQ(f.read_integer_attribute(g, "bond_count"), 5);

    const Snapshot s = small_snapshot(0, "");
    const auto info = [&](const char* name) { return f.dataset_info(g + "/" + name); };
    EXPECT_EQ(info("positions").type, H5Type::f64);
    EXPECT_EQ(info("positions").shape, (std::vector<std::uint64_t>{4, 3}));
    EXPECT_EQ(info("displacement").shape, (std::vector<std::uint64_t>{4, 3}));
    EXPECT_EQ(info("radius").shape, (std::vector<std::uint64_t>{4}));
    EXPECT_EQ(info("tag").type, H5Type::u8);
    EXPECT_EQ(info("bonds").type, H5Type::u32);
    EXPECT_EQ(info("bonds").shape, (std::vector<std::uint64_t>{5, 2}));
    EXPECT_EQ(info("bond_normal_force_N").type, H5Type::f32);
    EXPECT_EQ(info("bond_shear_force_N").type, H5Type::f32);
    EXPECT_EQ(info("bond_broken").type, H5Type::u8);
    EXPECT_EQ(info("bond_broken").shape, (std::vector<std::uint64_t>{5}));

    const auto pos = f.read_dataset<double>(g + "/positions");
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(pos[3 * i], s.x[i]);
        EXPECT_EQ(pos[3 * i + 1], s.y[i]);
        EXPECT_EQ(pos[3 * i + 2], s.z[i]);
    }
    const auto disp = f.read_dataset<double>(g + "/displacement");
    EXPECT_EQ(disp[3 * 3 + 0], s.ux[3]);
    EXPECT_EQ(disp[3 * 3 + 2], s.uz[3]);
    EXPECT_EQ(f.read_dataset<double>(g + "/radius"), s.radius);
    EXPECT_EQ(f.read_dataset<std::uint8_t>(g + "/tag"), s.tag);
    EXPECT_EQ(f.read_dataset<std::uint32_t>(g + "/bonds"),
              (std::vector<std::uint32_t>{0, 1, 0, 2, 1, 3, 2, 3, 0, 3}));
    EXPECT_EQ(f.read_dataset<float>(g + "/bond_normal_force_N"), s.bond_normal_force_N);
    EXPECT_EQ(f.read_dataset<float>(g + "/bond_shear_force_N"), s.bond_shear_force_N);
    EXPECT_EQ(f.read_dataset<std::uint8_t>(g + "/bond_broken"), s.bond_broken);
    EXPECT_EQ(f.read_string_attribute(g + "/bond_normal_force_N", "units"), "N");
    EXPECT_EQ(f.read_string_attribute(g + "/positions", "units"), "m");
    EXPECT_EQ(f.read_dataset<std::uint32_t>("/xdmf/point_ids_4"), (std::vector<std::uint32_t>{0, 1, 2, 3}));

    // Independently of the wrapper: the raw C API reads the bond connectivity as unsigned 32-bit.
    const hid_t raw = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(raw, 0);
    const hid_t d = H5Dopen2(raw, "/snapshots/0000/bonds", H5P_DEFAULT);
    ASSERT_GE(d, 0);
    const hid_t t = H5Dget_type(d);
    EXPECT_GT(H5Tequal(t, H5T_STD_U32LE), 0);
    std::uint32_t bonds[10] = {};
    EXPECT_GE(H5Dread(d, H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, bonds), 0);
    EXPECT_EQ(bonds[9], 3u);
    H5Tclose(t);
    H5Dclose(d);
    H5Fclose(raw);
}

TEST(ResultFile, OptionalSnapshotFieldsDefaultToZero) {
    const fs::path h5 = temp_dir() / "result.h5";
    Snapshot s = small_snapshot(0.5, "minimal");
    s.ux.clear();
    s.uy.clear();
    s.uz.clear();
    s.tag.clear();
    s.bond_normal_force_N.clear();
    s.bond_shear_force_N.clear();
    s.bond_broken.clear();
    {
        ResultFileWriter w(h5);
        w.add_snapshot(s);
    }  // destructor closes
    EXPECT_TRUE(check_result_file(h5).empty()) << nlohmann::json(check_result_file(h5)).dump(1);
    const H5File f = H5File::open_read_only(h5);
    EXPECT_EQ(f.read_dataset<double>("/snapshots/0000/displacement"), std::vector<double>(12, 0.0));
    EXPECT_EQ(f.read_dataset<std::uint8_t>("/snapshots/0000/tag"), std::vector<std::uint8_t>(4, 0));
    EXPECT_EQ(f.read_dataset<float>("/snapshots/0000/bond_shear_force_N"), std::vector<float>(5, 0.0f));
    EXPECT_EQ(f.read_dataset<std::uint8_t>("/snapshots/0000/bond_broken"), std::vector<std::uint8_t>(5, 0));
    EXPECT_EQ(read_curve(f).columns.size(), 0u);  // no curve written: empty, still valid
}

TEST(ResultFile, BadInputIsRejectedNamingTheField) {
    const fs::path h5 = temp_dir() / "result.h5";
    ResultFileWriter w(h5);
    Snapshot s = small_snapshot(0, "");
    s.radius.pop_back();
    try {
        w.add_snapshot(s);
        FAIL() << "expected a throw";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos) << e.what();
    }
    s = small_snapshot(0, "");
    s.bond_j[2] = 4;  // past the 4 particles
    EXPECT_THROW(w.add_snapshot(s), std::invalid_argument);
    s = small_snapshot(0, "");
    s.uy.clear();  // ux given, uy not
    EXPECT_THROW(w.add_snapshot(s), std::invalid_argument);
    EXPECT_EQ(w.snapshot_count(), 0u);

    CurveTable c = small_curve();
    c.rows[1].pop_back();
    EXPECT_THROW(w.write_curve(c), std::invalid_argument);
    c = small_curve();
    c.columns[1] = "a/b";
    EXPECT_THROW(w.write_curve(c), std::invalid_argument);
    EXPECT_THROW(w.write_attributes(nlohmann::json::array()), std::invalid_argument);
    w.write_curve(small_curve());
    EXPECT_THROW(w.write_curve(small_curve()), std::logic_error);
}

TEST(ResultFile, ABadPathThrowsWithThePath) {
    const fs::path h5 = temp_dir() / "missing_folder" / "result.h5";
    try {
        ResultFileWriter w(h5);
        FAIL() << "expected a throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(h5.string()), std::string::npos) << e.what();
    }
    const auto problems = check_result_file(h5);
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_NE(problems[0].find(h5.string()), std::string::npos);
}

TEST(ResultFile, LargeSnapshotIsCompressedAndH5dumpReadsTheFile) {
    const fs::path dir = temp_dir();
    const fs::path h5 = dir / "result.h5";
    Snapshot s;
    const std::size_t n = 20000;  // positions 480 KB: above the compression threshold
    for (std::size_t i = 0; i < n; ++i) {
        s.x.push_back(static_cast<double>(i % 200) * 3e-4);
        s.y.push_back(static_cast<double>(i / 200) * 2.6e-4);
        s.z.push_back(0);
        s.radius.push_back(1.5e-4);
        if (i + 1 < n) {
            s.bond_i.push_back(static_cast<std::uint32_t>(i));
            s.bond_j.push_back(static_cast<std::uint32_t>(i + 1));
        }
    }
    {
        ResultFileWriter w(h5);
        w.write_attributes({{"kind", "tensile"}});
        w.write_curve(small_curve());
        w.add_snapshot(s);
        w.close();
    }
    const H5File f = H5File::open_read_only(h5);
    EXPECT_EQ(f.dataset_info("/snapshots/0000/positions").deflate_level, 4);
    EXPECT_EQ(f.dataset_info("/snapshots/0000/bonds").deflate_level, 4);
    EXPECT_EQ(f.dataset_info("/snapshots/0000/tag").deflate_level, -1);  // 20 KB: contiguous
    EXPECT_TRUE(check_result_file(h5).empty());

    if (std::system("command -v h5dump >/dev/null 2>&1") != 0) GTEST_SKIP() << "h5dump not installed";
    const std::string cmd = "h5dump -H '" + h5.string() + "' > '" + (dir / "h5dump.txt").string() + "' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(ResultFile, TheFileIsWrittenUnderATemporaryNameAndRenamedOnlyWhenComplete) {
    const fs::path dir = temp_dir();
    const fs::path h5 = dir / "result.h5";
    ResultFileWriter w(h5);
    EXPECT_FALSE(fs::exists(h5));  // a reader never sees half a file under the final name
    EXPECT_TRUE(fs::exists(dir / "result.h5.tmp"));
    w.write_curve(small_curve());
    w.add_snapshot(small_snapshot(0.5, "a"));
    EXPECT_FALSE(fs::exists(h5));
    w.close();
    EXPECT_TRUE(fs::exists(h5));
    EXPECT_TRUE(fs::exists(dir / "result.xdmf"));
    EXPECT_FALSE(fs::exists(dir / "result.h5.tmp"));
    EXPECT_FALSE(fs::exists(dir / "result.xdmf.tmp"));
    EXPECT_TRUE(check_result_file(h5).empty());
}

TEST(ResultFile, AWriterDestroyedByAFailureLeavesNoFile) {
    const fs::path dir = temp_dir();
    const fs::path h5 = dir / "result.h5";
    try {
        ResultFileWriter w(h5);
        w.add_snapshot(small_snapshot(0.5, "a"));
        throw std::runtime_error("the job failed");
    } catch (const std::runtime_error&) {
    }
    EXPECT_TRUE(fs::is_empty(dir)) << "left: " << fs::directory_iterator(dir)->path();
}

// Needs the right to mount a tmpfs (skipped without it).
TEST(ResultFile, AFullDiskLeavesNoFileBehind) {
    const fs::path dir = temp_dir();
    const fs::path disk = dir / "disk";
    fs::create_directories(disk);
    if (std::system(("mount -t tmpfs -o size=1m tmpfs '" + disk.string() + "' 2>/dev/null").c_str()) != 0)
        GTEST_SKIP() << "cannot mount a tmpfs here";
    {
        Snapshot big;
        const std::size_t n = 200000;  // 4.8 MB of positions alone: more than the disk holds
        for (std::size_t i = 0; i < n; ++i) {
            big.x.push_back(static_cast<double>(i) * 1e-6);
            big.y.push_back(static_cast<double>(i % 7) * 1e-6);
            big.z.push_back(static_cast<double>(i % 13) * 1e-6);
            big.radius.push_back(1.5e-4);
        }
        bool threw = false;
        try {
            ResultFileWriter w(disk / "result.h5");
            w.add_snapshot(big);
            w.close();
        } catch (const std::runtime_error&) {
            threw = true;
        }
        EXPECT_TRUE(threw);
        EXPECT_TRUE(fs::is_empty(disk)) << "left: " << fs::directory_iterator(disk)->path();
    }
    EXPECT_EQ(std::system(("umount '" + disk.string() + "'").c_str()), 0);
}
