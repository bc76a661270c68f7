#pragma once
// A small RAII wrapper over the HDF5 C API (libhdf5, serial): one H5File owns one open file; every call
// takes an absolute object path ("/snapshots/0000/positions"). HDF5's automatic error printing is off and
// every failure is a std::runtime_error naming the file, the object and HDF5's own reason.
//
// Datasets are 1-D or 2-D (row-major) arrays of double, float, int32, uint32 or uint8, stored
// little-endian. Arrays above kCompressThresholdBytes are chunked and compressed (shuffle + deflate level
// kDeflateLevel); smaller ones are contiguous. Parent groups are created as needed.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <ranges>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <hdf5.h>

namespace gmdem::io {

// Element types a dataset may hold.
enum class H5Type { f64, f32, i32, u32, u8, other };

template <class T>
concept H5Element = std::same_as<T, double> || std::same_as<T, float> || std::same_as<T, std::int32_t> ||
    std::same_as<T, std::uint32_t> || std::same_as<T, std::uint8_t>;

template <H5Element T>
constexpr H5Type h5_type_of() {
    if constexpr (std::same_as<T, double>)
        return H5Type::f64;
    else if constexpr (std::same_as<T, float>)
        return H5Type::f32;
    else if constexpr (std::same_as<T, std::int32_t>)
        return H5Type::i32;
    else if constexpr (std::same_as<T, std::uint32_t>)
        return H5Type::u32;
    else
        return H5Type::u8;
}
std::size_t h5_type_size_bytes(H5Type t);  // 8, 4, 4, 4, 1; 0 for other
const char* h5_type_name(H5Type t);        // "f64", "f32", "i32", "u32", "u8", "other"

// Owns one HDF5 identifier (file, group, dataset, dataspace, attribute, type, property list) and closes it
// with the matching H5?close. Move-only.
class H5Handle {
  public:
    using Closer = herr_t (*)(hid_t);
    H5Handle() = default;
    H5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    H5Handle(H5Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
    H5Handle& operator=(H5Handle&& o) noexcept;
    H5Handle(const H5Handle&) = delete;
    H5Handle& operator=(const H5Handle&) = delete;
    ~H5Handle() { reset(); }

    hid_t get() const { return id_; }
    explicit operator bool() const { return id_ >= 0; }
    void reset() noexcept;
    herr_t close();  // closes now and returns the closer's status (negative: failed); no-op when empty

  private:
    hid_t id_ = H5I_INVALID_HID;
    Closer closer_ = nullptr;
};

struct DatasetInfo {
    H5Type type = H5Type::other;
    std::vector<std::uint64_t> shape;  // one entry per dimension
    bool chunked = false;
    int deflate_level = -1;  // -1: no deflate filter
    bool shuffle = false;
    std::uint64_t element_count() const;
};

class H5File {
  public:
    static constexpr std::size_t kCompressThresholdBytes = 64 * 1024;
    static constexpr unsigned kDeflateLevel = 4;
    static constexpr std::size_t kChunkTargetBytes = 256 * 1024;

    // Creates the file, truncating an existing one. Throws when the folder does not exist or is not writable.
    static H5File create(const std::filesystem::path& path);
    // Opens an existing file read-only. Throws when it is missing or not an HDF5 file.
    static H5File open_read_only(const std::filesystem::path& path);

    H5File(H5File&&) noexcept = default;
    H5File& operator=(H5File&&) noexcept = default;
    ~H5File() = default;  // closes without throwing; call close() to see errors

    const std::filesystem::path& path() const { return path_; }
    bool is_open() const { return static_cast<bool>(file_); }
    bool writable() const { return writable_; }
    hid_t id() const { return file_.get(); }  // the raw file id, for direct C API use
    void flush();
    void close();  // flushes and closes; throws on failure; a closed H5File throws on every other call

    // --- structure ---
    void create_group(std::string_view group_path);   // like mkdir -p; existing groups are fine
    bool exists(std::string_view object_path) const;  // every component is checked; "/" exists
    bool is_group(std::string_view object_path) const;
    bool is_dataset(std::string_view object_path) const;
    std::vector<std::string> list(std::string_view group_path) const;  // child names, sorted by name

    // --- datasets (fails if the dataset exists) ---
    template <std::ranges::contiguous_range R>
    requires H5Element<std::ranges::range_value_t<R>>
    void write_dataset(std::string_view dataset_path, const R& data) {
        using T = std::ranges::range_value_t<R>;
        const std::uint64_t dims[1] = {std::ranges::size(data)};
        write_raw(dataset_path, h5_type_of<T>(), std::ranges::data(data), dims);
    }
    // 2-D, row-major: data[r * cols + c]; data must hold rows * cols elements.
    template <std::ranges::contiguous_range R>
    requires H5Element<std::ranges::range_value_t<R>>
    void write_dataset(std::string_view dataset_path, const R& data, std::size_t rows, std::size_t cols) {
        using T = std::ranges::range_value_t<R>;
        check_size(dataset_path, std::ranges::size(data), rows, cols);
        const std::uint64_t dims[2] = {rows, cols};
        write_raw(dataset_path, h5_type_of<T>(), std::ranges::data(data), dims);
    }

    DatasetInfo dataset_info(std::string_view dataset_path) const;
    // Reads all elements (row-major for 2-D), converting numeric types to T as HDF5 does.
    template <H5Element T>
    std::vector<T> read_dataset(std::string_view dataset_path) const {
        const DatasetInfo info = dataset_info(dataset_path);
        std::vector<T> out(static_cast<std::size_t>(info.element_count()));
        read_raw(dataset_path, h5_type_of<T>(), out.data(), out.size());
        return out;
    }

    // --- attributes on any object ("/" is the file's root group); an existing attribute is replaced ---
    void write_attribute(std::string_view object_path, std::string_view name, std::string_view value);
    template <class T>
    requires std::is_arithmetic_v<T>
    void write_attribute(std::string_view object_path, std::string_view name, T value) {
        if constexpr (std::is_same_v<T, bool>) {
            const std::uint8_t v = value ? 1 : 0;
            write_numeric_attribute(object_path, name, NumKind::u8, &v);
        } else if constexpr (std::is_floating_point_v<T>) {
            const double v = static_cast<double>(value);
            write_numeric_attribute(object_path, name, NumKind::f64, &v);
        } else if constexpr (std::is_signed_v<T>) {
            const std::int64_t v = value;
            write_numeric_attribute(object_path, name, NumKind::i64, &v);
        } else {
            const std::uint64_t v = value;
            write_numeric_attribute(object_path, name, NumKind::u64, &v);
        }
    }
    bool has_attribute(std::string_view object_path, std::string_view name) const;
    std::vector<std::string> list_attributes(std::string_view object_path) const;  // in creation-name order
    std::string read_string_attribute(std::string_view object_path, std::string_view name) const;
    double read_numeric_attribute(std::string_view object_path, std::string_view name) const;
    std::int64_t read_integer_attribute(std::string_view object_path, std::string_view name) const;

  private:
    enum class NumKind { f64, i64, u64, u8 };
    H5File(std::filesystem::path path, H5Handle file, bool writable);

    void write_raw(std::string_view dataset_path, H5Type type, const void* data,
                   std::span<const std::uint64_t> dims);
    void read_raw(std::string_view dataset_path, H5Type type, void* out, std::size_t count) const;
    void write_numeric_attribute(std::string_view object_path, std::string_view name, NumKind kind,
                                 const void* value);
    void read_numeric_attribute_as(std::string_view object_path, std::string_view name, NumKind kind,
                                   void* value) const;
    void check_size(std::string_view dataset_path, std::size_t n, std::size_t rows, std::size_t cols) const;
    void require_open(std::string_view what) const;
    void require_writable(std::string_view what) const;
    H5Handle open_object(std::string_view object_path) const;
    [[noreturn]] void fail(std::string_view action, std::string_view object_path) const;

    std::filesystem::path path_;
    H5Handle file_;
    bool writable_ = false;
};

}  // namespace gmdem::io
