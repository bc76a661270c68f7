// H5File round trips, checked with the raw HDF5 C API (not only through the wrapper).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include "engine/io/hdf5_file.hpp"

namespace fs = std::filesystem;
using gmdem::io::DatasetInfo;
using gmdem::io::H5File;
using gmdem::io::H5Type;

namespace {

fs::path temp_dir() {
    const fs::path d = fs::path(GMDEM_BINARY_DIR) / "test-tmp" /
                       ("hdf5_file_" + std::to_string(::getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Raw C API helpers: every check below re-reads through these, never through H5File.
struct Raw {
    hid_t file;
    explicit Raw(const fs::path& p) : file(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
    ~Raw() {
        if (file >= 0) H5Fclose(file);
    }
    Raw(const Raw&) = delete;
    Raw& operator=(const Raw&) = delete;

    template <class T>
    std::vector<T> read(const char* path, hid_t mem_type, hid_t expected_file_type,
                        std::vector<hsize_t> shape) const {
        const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
        EXPECT_GE(d, 0) << path;
        const hid_t t = H5Dget_type(d);
        EXPECT_GT(H5Tequal(t, expected_file_type), 0) << path << ": stored type";
        H5Tclose(t);
        const hid_t s = H5Dget_space(d);
        const int rank = H5Sget_simple_extent_ndims(s);
        std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
        H5Sget_simple_extent_dims(s, dims.data(), nullptr);
        EXPECT_EQ(dims, shape) << path;
        const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(s));
        H5Sclose(s);
        std::vector<T> out(n);
        if (n > 0) {
            EXPECT_GE(H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0) << path;
        }
        H5Dclose(d);
        return out;
    }

    H5D_layout_t layout(const char* path, int* deflate_level) const {
        const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
        const hid_t p = H5Dget_create_plist(d);
        const H5D_layout_t l = H5Pget_layout(p);
        *deflate_level = -1;
        for (int i = 0; i < H5Pget_nfilters(p); ++i) {
            unsigned flags = 0, cd[4] = {};
            std::size_t ncd = 4;
            if (H5Pget_filter2(p, static_cast<unsigned>(i), &flags, &ncd, cd, 0, nullptr, nullptr) ==
                H5Z_FILTER_DEFLATE)
                *deflate_level = static_cast<int>(cd[0]);
        }
        H5Pclose(p);
        H5Dclose(d);
        return l;
    }

    std::string string_attr(const char* obj, const char* name) const {
        const hid_t a = H5Aopen_by_name(file, obj, name, H5P_DEFAULT, H5P_DEFAULT);
        EXPECT_GE(a, 0) << obj << "@" << name;
        const hid_t t = H5Aget_type(a);
        EXPECT_EQ(H5Tget_class(t), H5T_STRING);
        std::string buf(H5Tget_size(t), '\0');
        H5Aread(a, t, buf.data());
        H5Tclose(t);
        H5Aclose(a);
        return buf.substr(0, buf.find('\0'));
    }

    template <class T>
    T numeric_attr(const char* obj, const char* name, hid_t mem_type, hid_t expected_file_type) const {
        const hid_t a = H5Aopen_by_name(file, obj, name, H5P_DEFAULT, H5P_DEFAULT);
        EXPECT_GE(a, 0) << obj << "@" << name;
        const hid_t t = H5Aget_type(a);
        EXPECT_GT(H5Tequal(t, expected_file_type), 0) << obj << "@" << name;
        H5Tclose(t);
        T v{};
        H5Aread(a, mem_type, &v);
        H5Aclose(a);
        return v;
    }
};

// Redirects the process's stderr (fd 2) into a file while alive: HDF5's automatic error printing would go
// there.
class StderrCapture {
  public:
    explicit StderrCapture(fs::path file) : file_(std::move(file)) {
        std::fflush(stderr);
        saved_ = ::dup(2);
        std::FILE* f = std::fopen(file_.c_str(), "w");
        ::dup2(::fileno(f), 2);
        std::fclose(f);
    }
    ~StderrCapture() { restore(); }
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;
    std::uintmax_t restore() {
        if (saved_ >= 0) {
            std::fflush(stderr);
            ::dup2(saved_, 2);
            ::close(saved_);
            saved_ = -1;
        }
        return fs::file_size(file_);
    }

  private:
    fs::path file_;
    int saved_ = -1;
};

}  // namespace

TEST(Hdf5File, RoundTripsEveryElementType1DAnd2D) {
    const fs::path p = temp_dir() / "types.h5";
    const std::vector<double> f64 = {1.5, -2.25, 3.0e-300, 4.0e300, 0.0, 6.125};
    const std::vector<float> f32 = {1.5f, -2.25f, 3.0e-30f, 4.0e30f, 0.0f, 6.125f};
    const std::vector<std::int32_t> i32 = {-2147483647 - 1, -1, 0, 1, 2147483647, 42};
    const std::vector<std::uint32_t> u32 = {0u, 1u, 4294967295u, 7u, 8u, 9u};
    const std::vector<std::uint8_t> u8 = {0, 1, 127, 128, 255, 3};
    {
        H5File f = H5File::create(p);
        f.write_dataset("/one/f64", f64);
        f.write_dataset("/one/f32", f32);
        f.write_dataset("/one/i32", i32);
        f.write_dataset("/one/u32", u32);
        f.write_dataset("/one/u8", u8);
        f.write_dataset("/two/f64", f64, 2, 3);
        f.write_dataset("/two/f32", f32, 3, 2);
        f.write_dataset("/two/i32", i32, 6, 1);
        f.write_dataset("/two/u32", u32, 2, 3);
        f.write_dataset("/two/u8", u8, 1, 6);
        f.write_dataset("/empty", std::vector<double>{});
        f.close();
    }
    Raw raw(p);
    ASSERT_GE(raw.file, 0);
    EXPECT_EQ(raw.read<double>("/one/f64", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {6}), f64);
    EXPECT_EQ(raw.read<float>("/one/f32", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, {6}), f32);
    EXPECT_EQ(raw.read<std::int32_t>("/one/i32", H5T_NATIVE_INT32, H5T_STD_I32LE, {6}), i32);
    EXPECT_EQ(raw.read<std::uint32_t>("/one/u32", H5T_NATIVE_UINT32, H5T_STD_U32LE, {6}), u32);
    EXPECT_EQ(raw.read<std::uint8_t>("/one/u8", H5T_NATIVE_UINT8, H5T_STD_U8LE, {6}), u8);
    EXPECT_EQ(raw.read<double>("/two/f64", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {2, 3}), f64);
    EXPECT_EQ(raw.read<float>("/two/f32", H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, {3, 2}), f32);
    EXPECT_EQ(raw.read<std::int32_t>("/two/i32", H5T_NATIVE_INT32, H5T_STD_I32LE, {6, 1}), i32);
    EXPECT_EQ(raw.read<std::uint32_t>("/two/u32", H5T_NATIVE_UINT32, H5T_STD_U32LE, {2, 3}), u32);
    EXPECT_EQ(raw.read<std::uint8_t>("/two/u8", H5T_NATIVE_UINT8, H5T_STD_U8LE, {1, 6}), u8);
    EXPECT_TRUE(raw.read<double>("/empty", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {0}).empty());

    // And back through the wrapper, with its shape/type report.
    const H5File f = H5File::open_read_only(p);
    EXPECT_EQ(f.read_dataset<double>("/two/f64"), f64);
    EXPECT_EQ(f.read_dataset<std::uint32_t>("/two/u32"), u32);
    EXPECT_EQ(f.read_dataset<std::uint8_t>("/one/u8"), u8);
    const DatasetInfo info = f.dataset_info("/two/f32");
    EXPECT_EQ(info.type, H5Type::f32);
    EXPECT_EQ(info.shape, (std::vector<std::uint64_t>{3, 2}));
    EXPECT_EQ(f.dataset_info("/one/i32").type, H5Type::i32);
    EXPECT_EQ(f.dataset_info("/one/u8").type, H5Type::u8);
    // Numeric conversion on read, as HDF5 does it.
    const auto as_double = f.read_dataset<double>("/one/u8");
    EXPECT_EQ(as_double[4], 255.0);
}

TEST(Hdf5File, LargeArraysAreChunkedAndDeflatedSmallOnesContiguous) {
    const fs::path p = temp_dir() / "compress.h5";
    std::vector<double> big(200000);  // 1.6 MB
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<double>(i % 1000) * 0.5;
    std::vector<std::uint32_t> big2d(3 * 40000);
    std::iota(big2d.begin(), big2d.end(), 0u);
    const std::vector<float> small(100, 1.0f);
    {
        H5File f = H5File::create(p);
        f.write_dataset("/big", big);
        f.write_dataset("/big2d", big2d, 40000, 3);
        f.write_dataset("/small", small);
        f.close();
    }
    {
        Raw raw(p);
        int level = 0;
        EXPECT_EQ(raw.layout("/big", &level), H5D_CHUNKED);
        EXPECT_EQ(level, 4);
        EXPECT_EQ(raw.layout("/big2d", &level), H5D_CHUNKED);
        EXPECT_EQ(level, 4);
        EXPECT_EQ(raw.layout("/small", &level), H5D_CONTIGUOUS);
        EXPECT_EQ(level, -1);
        EXPECT_EQ(raw.read<double>("/big", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {200000}), big);
        EXPECT_EQ(raw.read<std::uint32_t>("/big2d", H5T_NATIVE_UINT32, H5T_STD_U32LE, {40000, 3}), big2d);
    }
    // Compression actually happened: the file is far smaller than the raw bytes.
    EXPECT_LT(fs::file_size(p), (big.size() * 8 + big2d.size() * 4) / 4);
    const H5File f = H5File::open_read_only(p);
    const DatasetInfo info = f.dataset_info("/big");
    EXPECT_TRUE(info.chunked);
    EXPECT_EQ(info.deflate_level, 4);
    EXPECT_TRUE(info.shuffle);
    EXPECT_FALSE(f.dataset_info("/small").chunked);
}

TEST(Hdf5File, AttributesOnFileGroupsAndDatasets) {
    const fs::path p = temp_dir() / "attrs.h5";
    const std::string long_text(100000, 'j');  // above the 64 KiB compact-attribute limit
    {
        H5File f = H5File::create(p);
        f.create_group("/a/b/c");
        f.write_dataset("/a/data", std::vector<double>{1, 2, 3});
        f.write_attribute("/", "title", "gmdem test");
        f.write_attribute("/", "pi", 3.14159);
        f.write_attribute("/", "count", 42);
        f.write_attribute("/", "big_unsigned", std::uint64_t{18446744073709551615ull});
        f.write_attribute("/", "flag", true);
        f.write_attribute("/", "long", long_text);
        f.write_attribute("/a/b", "units", "N");
        f.write_attribute("/a/data", "units", "m");
        f.write_attribute("/a/data", "scale", 2.5f);
        f.write_attribute("/a/data", "units", "mm");  // replaces
        f.write_attribute("/", "empty", "");
        f.close();
    }
    {
        Raw raw(p);
        EXPECT_EQ(raw.string_attr("/", "title"), "gmdem test");
        EXPECT_EQ(raw.string_attr("/", "long"), long_text);
        EXPECT_EQ(raw.string_attr("/", "empty"), "");
        EXPECT_EQ(raw.string_attr("/a/b", "units"), "N");
        EXPECT_EQ(raw.string_attr("/a/data", "units"), "mm");
        EXPECT_EQ(raw.numeric_attr<double>("/", "pi", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE), 3.14159);
        EXPECT_EQ(raw.numeric_attr<std::int64_t>("/", "count", H5T_NATIVE_INT64, H5T_STD_I64LE), 42);
        EXPECT_EQ(raw.numeric_attr<std::uint64_t>("/", "big_unsigned", H5T_NATIVE_UINT64, H5T_STD_U64LE),
                  18446744073709551615ull);
        EXPECT_EQ(raw.numeric_attr<std::uint8_t>("/", "flag", H5T_NATIVE_UINT8, H5T_STD_U8LE), 1);
        EXPECT_EQ(raw.numeric_attr<double>("/a/data", "scale", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE), 2.5);
    }
    const H5File f = H5File::open_read_only(p);
    EXPECT_EQ(f.read_string_attribute("/", "title"), "gmdem test");
    EXPECT_EQ(f.read_string_attribute("/", "long"), long_text);
    EXPECT_DOUBLE_EQ(f.read_numeric_attribute("/", "pi"), 3.14159);
    EXPECT_EQ(f.read_integer_attribute("/", "count"), 42);
    EXPECT_EQ(f.read_integer_attribute("/", "flag"), 1);
    EXPECT_TRUE(f.has_attribute("/a/data", "units"));
    EXPECT_FALSE(f.has_attribute("/a/data", "nope"));
    EXPECT_EQ(f.list_attributes("/a/data"), (std::vector<std::string>{"scale", "units"}));
    EXPECT_THROW((void)f.read_numeric_attribute("/", "title"), std::runtime_error);
    EXPECT_THROW((void)f.read_string_attribute("/", "pi"), std::runtime_error);
}

TEST(Hdf5File, GroupsNestAndList) {
    const fs::path p = temp_dir() / "groups.h5";
    H5File f = H5File::create(p);
    f.create_group("/x/y/z");
    f.create_group("/x/y/z");  // idempotent
    f.create_group("x/w");     // relative paths are from the root
    f.write_dataset("/x/y/d", std::vector<std::uint8_t>{1});
    EXPECT_TRUE(f.exists("/"));
    EXPECT_TRUE(f.exists("/x/y/z"));
    EXPECT_TRUE(f.is_group("/x/y"));
    EXPECT_TRUE(f.is_dataset("/x/y/d"));
    EXPECT_FALSE(f.exists("/x/q/z"));
    EXPECT_FALSE(f.exists("/x/y/d/under_a_dataset"));
    EXPECT_EQ(f.list("/x"), (std::vector<std::string>{"w", "y"}));
    EXPECT_EQ(f.list("/x/y"), (std::vector<std::string>{"d", "z"}));
    EXPECT_EQ(f.list("/"), (std::vector<std::string>{"x"}));
    EXPECT_THROW(f.create_group("/x/y/d"), std::runtime_error);  // a dataset is there
    f.close();

    // The raw API sees the same structure.
    Raw raw(p);
    EXPECT_GT(H5Lexists(raw.file, "/x/y/z", H5P_DEFAULT), 0);
    const hid_t g = H5Gopen2(raw.file, "/x/w", H5P_DEFAULT);
    EXPECT_GE(g, 0);
    H5Gclose(g);
}

TEST(Hdf5File, ErrorsNameTheFileAndTheObject) {
    const fs::path dir = temp_dir();
    StderrCapture quiet(dir / "stderr.txt");
    const fs::path missing_dir = dir / "no_such_folder" / "x.h5";
    try {
        (void)H5File::create(missing_dir);
        FAIL() << "expected a throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(missing_dir.string()), std::string::npos) << e.what();
    }
    const fs::path missing_file = dir / "absent.h5";
    try {
        (void)H5File::open_read_only(missing_file);
        FAIL() << "expected a throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(missing_file.string()), std::string::npos) << e.what();
    }
    const fs::path not_hdf5 = dir / "text.h5";
    {
        std::FILE* fp = std::fopen(not_hdf5.c_str(), "w");
        std::fputs("not an hdf5 file\n", fp);
        std::fclose(fp);
    }
    try {
        (void)H5File::open_read_only(not_hdf5);
        FAIL() << "expected a throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(not_hdf5.string()), std::string::npos) << e.what();
    }

    const fs::path p = dir / "ok.h5";
    {
        H5File f = H5File::create(p);
        f.write_dataset("/d", std::vector<double>{1, 2});
        try {
            f.write_dataset("/d", std::vector<double>{1, 2});
            FAIL() << "expected a throw";
        } catch (const std::runtime_error& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find("/d"), std::string::npos) << m;
            EXPECT_NE(m.find(p.string()), std::string::npos) << m;
        }
        EXPECT_THROW(f.write_dataset("/e", std::vector<double>{1, 2, 3}, 2, 2), std::invalid_argument);
        f.close();
        EXPECT_THROW(f.write_dataset("/f", std::vector<double>{1}), std::runtime_error);  // closed
    }
    const H5File f = H5File::open_read_only(p);
    try {
        (void)f.read_dataset<double>("/nope/deeper");
        FAIL() << "expected a throw";
    } catch (const std::runtime_error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("/nope/deeper"), std::string::npos) << m;
        EXPECT_NE(m.find(p.string()), std::string::npos) << m;
    }
    EXPECT_THROW((void)f.read_string_attribute("/d", "missing"), std::runtime_error);
    EXPECT_THROW((void)f.list("/d"), std::runtime_error);  // not a group
    H5File& writable_view = const_cast<H5File&>(f);
    try {
        writable_view.write_attribute("/", "x", 1.0);
        FAIL() << "expected a throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
    }
    // HDF5's own error printing is off: none of the failing calls above wrote to stderr, and the error
    // stack is left clear.
    EXPECT_EQ(quiet.restore(), 0u) << "HDF5 printed errors to stderr";
    EXPECT_EQ(H5Eget_num(H5E_DEFAULT), 0);
}

TEST(Hdf5File, TruncatesAnExistingFileAndMoves) {
    const fs::path p = temp_dir() / "trunc.h5";
    {
        H5File f = H5File::create(p);
        f.write_dataset("/old", std::vector<double>{1});
    }  // destructor closes
    H5File a = H5File::create(p);
    EXPECT_FALSE(a.exists("/old"));
    H5File b = std::move(a);
    b.write_dataset("/new", std::vector<double>{2});
    b.close();
    EXPECT_EQ(H5File::open_read_only(p).read_dataset<double>("/new"), std::vector<double>{2});
}
