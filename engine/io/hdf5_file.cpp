#include "engine/io/hdf5_file.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <utility>

namespace gmdem::io {
namespace {

// Every public entry point builds one of these: it turns off HDF5's automatic error printing for the
// calling thread (the error stack is per thread in thread-safe builds) and, for a library built without
// thread safety, serialises all HDF5 calls of the process.
class ApiGuard {
  public:
    ApiGuard() {
        thread_local bool silenced = false;
        if (!silenced) {
            H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
            silenced = true;
        }
    }

  private:
#ifndef H5_HAVE_THREADSAFE
    static std::recursive_mutex& mutex() {
        static std::recursive_mutex m;
        return m;
    }
    std::lock_guard<std::recursive_mutex> lock_{mutex()};
#endif
};

// HDF5's reason from its error stack: the API-level description and, when different, the innermost
// (most specific) one, e.g. "unable to open file: file signature not found". Clears the stack.
std::string take_hdf5_error() {
    std::vector<std::string> descs;  // innermost first
    auto walk = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        if (e->desc != nullptr) static_cast<std::vector<std::string>*>(data)->emplace_back(e->desc);
        return 0;
    };
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &descs);
    H5Eclear2(H5E_DEFAULT);
    if (descs.empty()) return {};
    if (descs.size() == 1 || descs.front() == descs.back()) return descs.back();
    return descs.back() + ": " + descs.front();
}

hid_t file_type(H5Type t) {
    switch (t) {
        case H5Type::f64:
            return H5T_IEEE_F64LE;
        case H5Type::f32:
            return H5T_IEEE_F32LE;
        case H5Type::i32:
            return H5T_STD_I32LE;
        case H5Type::u32:
            return H5T_STD_U32LE;
        case H5Type::u8:
            return H5T_STD_U8LE;
        case H5Type::other:
            break;
    }
    throw std::invalid_argument("HDF5: no file type for element type 'other'");
}

hid_t memory_type(H5Type t) {
    switch (t) {
        case H5Type::f64:
            return H5T_NATIVE_DOUBLE;
        case H5Type::f32:
            return H5T_NATIVE_FLOAT;
        case H5Type::i32:
            return H5T_NATIVE_INT32;
        case H5Type::u32:
            return H5T_NATIVE_UINT32;
        case H5Type::u8:
            return H5T_NATIVE_UINT8;
        case H5Type::other:
            break;
    }
    throw std::invalid_argument("HDF5: no memory type for element type 'other'");
}

H5Type classify(hid_t type) {
    const H5T_class_t cls = H5Tget_class(type);
    const std::size_t size = H5Tget_size(type);
    if (cls == H5T_FLOAT) {
        if (size == 8) return H5Type::f64;
        if (size == 4) return H5Type::f32;
    } else if (cls == H5T_INTEGER) {
        const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
        if (size == 4) return is_signed ? H5Type::i32 : H5Type::u32;
        if (size == 1 && !is_signed) return H5Type::u8;
    }
    return H5Type::other;
}

// Splits "/a/b/c" (or "a/b/c") into its components; empty components are dropped.
std::vector<std::string> components(std::string_view path) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (i < path.size()) {
        const std::size_t j = std::min(path.find('/', i), path.size());
        if (j > i) out.emplace_back(path.substr(i, j - i));
        i = j + 1;
    }
    return out;
}

std::string normalise(std::string_view path) {
    std::string out;
    for (const auto& c : components(path)) out += "/" + c;
    return out.empty() ? "/" : out;
}

}  // namespace

std::size_t h5_type_size_bytes(H5Type t) {
    switch (t) {
        case H5Type::f64:
            return 8;
        case H5Type::f32:
        case H5Type::i32:
        case H5Type::u32:
            return 4;
        case H5Type::u8:
            return 1;
        case H5Type::other:
            break;
    }
    return 0;
}

const char* h5_type_name(H5Type t) {
    switch (t) {
        case H5Type::f64:
            return "f64";
        case H5Type::f32:
            return "f32";
        case H5Type::i32:
            return "i32";
        case H5Type::u32:
            return "u32";
        case H5Type::u8:
            return "u8";
        case H5Type::other:
            break;
    }
    return "other";
}

// ---------------------------------------------------------------------------------------------- H5Handle

H5Handle& H5Handle::operator=(H5Handle&& o) noexcept {
    if (this != &o) {
        reset();
        id_ = std::exchange(o.id_, H5I_INVALID_HID);
        closer_ = o.closer_;
    }
    return *this;
}

void H5Handle::reset() noexcept {
    if (id_ >= 0 && closer_ != nullptr) {
        ApiGuard guard;
        closer_(id_);
        H5Eclear2(H5E_DEFAULT);
    }
    id_ = H5I_INVALID_HID;
}

herr_t H5Handle::close() {
    herr_t status = 0;
    if (id_ >= 0 && closer_ != nullptr) {
        ApiGuard guard;
        status = closer_(id_);
    }
    id_ = H5I_INVALID_HID;
    return status;
}

std::uint64_t DatasetInfo::element_count() const {
    std::uint64_t n = 1;
    for (const auto d : shape) n *= d;
    return n;
}

// ------------------------------------------------------------------------------------------------ H5File

H5File::H5File(std::filesystem::path path, H5Handle file, bool writable)
    : path_(std::move(path)), file_(std::move(file)), writable_(writable) {}

H5File H5File::create(const std::filesystem::path& path) {
    ApiGuard guard;
    // Format of HDF5 1.8 and later: allows attributes above 64 KiB (dense storage), read by every current
    // tool.
    H5Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!fapl || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0) {
        const std::string why = take_hdf5_error();
        throw std::runtime_error("HDF5: cannot set up file access for '" + path.string() + "': " + why);
    }
    H5Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
    if (!file) {
        const std::string why = take_hdf5_error();
        throw std::runtime_error("HDF5: cannot create file '" + path.string() + "': " + why);
    }
    return H5File(path, std::move(file), true);
}

H5File H5File::open_read_only(const std::filesystem::path& path) {
    ApiGuard guard;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw std::runtime_error("HDF5: cannot open file '" + path.string() + "': no such file");
    H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file) {
        const std::string why = take_hdf5_error();
        throw std::runtime_error("HDF5: cannot open file '" + path.string() + "' read-only: " + why);
    }
    return H5File(path, std::move(file), false);
}

void H5File::fail(std::string_view action, std::string_view object_path) const {
    const std::string why = take_hdf5_error();
    std::string msg = "HDF5: " + std::string(action) + " '" + std::string(object_path) + "' in file '" +
                      path_.string() + "'";
    if (!why.empty()) msg += ": " + why;
    throw std::runtime_error(msg);
}

void H5File::require_open(std::string_view what) const {
    if (!file_)
        throw std::runtime_error("HDF5: file '" + path_.string() + "' is closed (accessing '" +
                                 std::string(what) + "')");
}

void H5File::require_writable(std::string_view what) const {
    require_open(what);
    if (!writable_)
        throw std::runtime_error("HDF5: file '" + path_.string() + "' is open read-only (writing '" +
                                 std::string(what) + "')");
}

void H5File::flush() {
    ApiGuard guard;
    require_open("/");
    if (H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush", "/");
}

void H5File::close() {
    ApiGuard guard;
    if (!file_) return;
    if (writable_ && H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) < 0) {
        file_.reset();
        fail("cannot flush", "/");
    }
    if (file_.close() < 0) fail("cannot close", "/");
}

bool H5File::exists(std::string_view object_path) const {
    ApiGuard guard;
    require_open(object_path);
    const auto parts = components(object_path);
    std::string prefix;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        prefix += "/" + parts[i];
        const htri_t link = H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT);
        if (link < 0) fail("cannot look up", prefix);
        if (link == 0) return false;
        const htri_t obj = H5Oexists_by_name(file_.get(), prefix.c_str(), H5P_DEFAULT);
        if (obj <= 0) {  // a dangling soft or external link
            H5Eclear2(H5E_DEFAULT);
            return false;
        }
        if (i + 1 < parts.size()) {  // an intermediate component must be a group
            H5Handle o(H5Oopen(file_.get(), prefix.c_str(), H5P_DEFAULT), H5Oclose);
            if (!o) fail("cannot open", prefix);
            if (H5Iget_type(o.get()) != H5I_GROUP) return false;
        }
    }
    return true;
}

H5Handle H5File::open_object(std::string_view object_path) const {
    const std::string p = normalise(object_path);
    if (!exists(p)) {
        throw std::runtime_error("HDF5: no object '" + p + "' in file '" + path_.string() + "'");
    }
    H5Handle obj(H5Oopen(file_.get(), p.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj) fail("cannot open", p);
    return obj;
}

bool H5File::is_group(std::string_view object_path) const {
    ApiGuard guard;
    if (!exists(object_path)) return false;
    H5Handle obj = open_object(object_path);
    return H5Iget_type(obj.get()) == H5I_GROUP;
}

bool H5File::is_dataset(std::string_view object_path) const {
    ApiGuard guard;
    if (!exists(object_path)) return false;
    H5Handle obj = open_object(object_path);
    return H5Iget_type(obj.get()) == H5I_DATASET;
}

void H5File::create_group(std::string_view group_path) {
    ApiGuard guard;
    require_writable(group_path);
    std::string prefix;
    for (const auto& c : components(group_path)) {
        prefix += "/" + c;
        if (exists(prefix)) {
            if (!is_group(prefix))
                throw std::runtime_error("HDF5: cannot create group '" + prefix + "' in file '" +
                                         path_.string() + "': a dataset of that name exists");
            continue;
        }
        H5Handle g(H5Gcreate2(file_.get(), prefix.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
        if (!g) fail("cannot create group", prefix);
    }
}

std::vector<std::string> H5File::list(std::string_view group_path) const {
    ApiGuard guard;
    const std::string p = normalise(group_path);
    H5Handle obj = open_object(p);
    if (H5Iget_type(obj.get()) != H5I_GROUP)
        throw std::runtime_error("HDF5: '" + p + "' in file '" + path_.string() + "' is not a group");
    H5G_info_t info{};
    if (H5Gget_info(obj.get(), &info) < 0) fail("cannot list group", p);
    std::vector<std::string> names;
    names.reserve(info.nlinks);
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        const ssize_t len =
            H5Lget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (len < 0) fail("cannot list group", p);
        std::string name(static_cast<std::size_t>(len) + 1, '\0');
        if (H5Lget_name_by_idx(obj.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                               H5P_DEFAULT) < 0)
            fail("cannot list group", p);
        name.resize(static_cast<std::size_t>(len));
        names.push_back(std::move(name));
    }
    std::sort(names.begin(), names.end());
    return names;
}

void H5File::check_size(std::string_view dataset_path, std::size_t n, std::size_t rows,
                        std::size_t cols) const {
    if (n != rows * cols)
        throw std::invalid_argument("HDF5: dataset '" + std::string(dataset_path) + "' for file '" +
                                    path_.string() + "': " + std::to_string(n) +
                                    " elements given for shape " + std::to_string(rows) + " x " +
                                    std::to_string(cols));
}

void H5File::write_raw(std::string_view dataset_path, H5Type type, const void* data,
                       std::span<const std::uint64_t> dims) {
    ApiGuard guard;
    const std::string p = normalise(dataset_path);
    require_writable(p);
    const auto parts = components(p);
    if (parts.empty()) throw std::invalid_argument("HDF5: a dataset cannot be the root group");
    const std::string parent = p.substr(0, p.size() - parts.back().size() - 1);
    if (!parent.empty()) create_group(parent);
    if (exists(p))
        throw std::runtime_error("HDF5: cannot write dataset '" + p + "' in file '" + path_.string() +
                                 "': it exists");

    const int rank = static_cast<int>(dims.size());
    std::vector<hsize_t> hdims(dims.begin(), dims.end());
    std::uint64_t count = 1;
    for (const auto d : dims) count *= d;
    const std::size_t elem = h5_type_size_bytes(type);

    H5Handle space(H5Screate_simple(rank, hdims.data(), nullptr), H5Sclose);
    if (!space) fail("cannot create dataspace for", p);
    H5Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    if (!dcpl) fail("cannot create properties for", p);
    if (count * elem > kCompressThresholdBytes) {
        // Chunks of whole rows, about kChunkTargetBytes each.
        std::vector<hsize_t> chunk(hdims);
        const std::uint64_t row_bytes = elem * (rank == 2 ? dims[1] : 1);
        const std::uint64_t rows =
            std::max<std::uint64_t>(1, kChunkTargetBytes / std::max<std::uint64_t>(1, row_bytes));
        chunk[0] = std::min<hsize_t>(hdims[0], rows);
        if (H5Pset_chunk(dcpl.get(), rank, chunk.data()) < 0) fail("cannot chunk", p);
        if (H5Pset_shuffle(dcpl.get()) < 0) fail("cannot set shuffle filter on", p);
        if (H5Pset_deflate(dcpl.get(), kDeflateLevel) < 0) fail("cannot set deflate filter on", p);
    }
    H5Handle dset(H5Dcreate2(file_.get(), p.c_str(), file_type(type), space.get(), H5P_DEFAULT, dcpl.get(),
                             H5P_DEFAULT),
                  H5Dclose);
    if (!dset) fail("cannot create dataset", p);
    if (count > 0 && H5Dwrite(dset.get(), memory_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        fail("cannot write dataset", p);
    if (dset.close() < 0) fail("cannot close dataset", p);
}

DatasetInfo H5File::dataset_info(std::string_view dataset_path) const {
    ApiGuard guard;
    const std::string p = normalise(dataset_path);
    H5Handle obj = open_object(p);
    if (H5Iget_type(obj.get()) != H5I_DATASET)
        throw std::runtime_error("HDF5: '" + p + "' in file '" + path_.string() + "' is not a dataset");
    DatasetInfo info;
    H5Handle type(H5Dget_type(obj.get()), H5Tclose);
    if (!type) fail("cannot read the type of", p);
    info.type = classify(type.get());
    H5Handle space(H5Dget_space(obj.get()), H5Sclose);
    if (!space) fail("cannot read the shape of", p);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) fail("cannot read the shape of", p);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
        fail("cannot read the shape of", p);
    info.shape.assign(dims.begin(), dims.end());
    H5Handle dcpl(H5Dget_create_plist(obj.get()), H5Pclose);
    if (!dcpl) fail("cannot read the properties of", p);
    info.chunked = H5Pget_layout(dcpl.get()) == H5D_CHUNKED;
    const int nfilters = H5Pget_nfilters(dcpl.get());
    for (int i = 0; i < nfilters; ++i) {
        unsigned flags = 0;
        unsigned cd[8] = {};
        std::size_t ncd = 8;
        unsigned config = 0;
        const H5Z_filter_t f =
            H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &ncd, cd, 0, nullptr, &config);
        if (f == H5Z_FILTER_DEFLATE) info.deflate_level = ncd > 0 ? static_cast<int>(cd[0]) : 0;
        if (f == H5Z_FILTER_SHUFFLE) info.shuffle = true;
    }
    return info;
}

void H5File::read_raw(std::string_view dataset_path, H5Type type, void* out, std::size_t count) const {
    ApiGuard guard;
    const std::string p = normalise(dataset_path);
    H5Handle obj = open_object(p);
    if (H5Iget_type(obj.get()) != H5I_DATASET)
        throw std::runtime_error("HDF5: '" + p + "' in file '" + path_.string() + "' is not a dataset");
    if (count == 0) return;
    if (H5Dread(obj.get(), memory_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
        fail(std::string("cannot read as ") + h5_type_name(type) + " dataset", p);
}

// ------------------------------------------------------------------------------------------ attributes

namespace {
// Removes an existing attribute of that name so that the caller can create it afresh.
bool delete_if_present(hid_t obj, const std::string& name) {
    const htri_t has = H5Aexists(obj, name.c_str());
    if (has < 0) return false;
    if (has > 0 && H5Adelete(obj, name.c_str()) < 0) return false;
    return true;
}
}  // namespace

void H5File::write_attribute(std::string_view object_path, std::string_view name, std::string_view value) {
    ApiGuard guard;
    const std::string p = normalise(object_path);
    const std::string n(name);
    const std::string where = p + "@" + n;
    require_writable(where);
    H5Handle obj = open_object(p);
    if (!delete_if_present(obj.get(), n)) fail("cannot replace attribute", where);
    // Fixed-length, NUL-terminated UTF-8: what h5py, h5dump and ParaView read without fuss.
    H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    if (!type || H5Tset_size(type.get(), value.size() + 1) < 0 ||
        H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
        fail("cannot make string type for attribute", where);
    H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    if (!space) fail("cannot create dataspace for attribute", where);
    H5Handle attr(H5Acreate2(obj.get(), n.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                  H5Aclose);
    if (!attr) fail("cannot create attribute", where);
    const std::string buf(value);  // NUL-terminated copy
    if (H5Awrite(attr.get(), type.get(), buf.c_str()) < 0) fail("cannot write attribute", where);
    if (attr.close() < 0) fail("cannot close attribute", where);
}

void H5File::write_numeric_attribute(std::string_view object_path, std::string_view name, NumKind kind,
                                     const void* value) {
    ApiGuard guard;
    const std::string p = normalise(object_path);
    const std::string n(name);
    const std::string where = p + "@" + n;
    require_writable(where);
    H5Handle obj = open_object(p);
    if (!delete_if_present(obj.get(), n)) fail("cannot replace attribute", where);
    hid_t ftype = H5T_IEEE_F64LE, mtype = H5T_NATIVE_DOUBLE;
    switch (kind) {
        case NumKind::f64:
            break;
        case NumKind::i64:
            ftype = H5T_STD_I64LE;
            mtype = H5T_NATIVE_INT64;
            break;
        case NumKind::u64:
            ftype = H5T_STD_U64LE;
            mtype = H5T_NATIVE_UINT64;
            break;
        case NumKind::u8:
            ftype = H5T_STD_U8LE;
            mtype = H5T_NATIVE_UINT8;
            break;
    }
    H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    if (!space) fail("cannot create dataspace for attribute", where);
    H5Handle attr(H5Acreate2(obj.get(), n.c_str(), ftype, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!attr) fail("cannot create attribute", where);
    if (H5Awrite(attr.get(), mtype, value) < 0) fail("cannot write attribute", where);
    if (attr.close() < 0) fail("cannot close attribute", where);
}

bool H5File::has_attribute(std::string_view object_path, std::string_view name) const {
    ApiGuard guard;
    const std::string p = normalise(object_path);
    H5Handle obj = open_object(p);
    const htri_t has = H5Aexists(obj.get(), std::string(name).c_str());
    if (has < 0) fail("cannot look up attribute", p + "@" + std::string(name));
    return has > 0;
}

std::vector<std::string> H5File::list_attributes(std::string_view object_path) const {
    ApiGuard guard;
    const std::string p = normalise(object_path);
    H5Handle obj = open_object(p);
    std::vector<std::string> names;
    auto collect = [](hid_t, const char* attr_name, const H5A_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(attr_name);
        return 0;
    };
    hsize_t idx = 0;
    if (H5Aiterate2(obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect, &names) < 0)
        fail("cannot list attributes of", p);
    return names;
}

std::string H5File::read_string_attribute(std::string_view object_path, std::string_view name) const {
    ApiGuard guard;
    const std::string p = normalise(object_path);
    const std::string n(name);
    const std::string where = p + "@" + n;
    H5Handle obj = open_object(p);
    H5Handle attr(H5Aopen(obj.get(), n.c_str(), H5P_DEFAULT), H5Aclose);
    if (!attr) fail("cannot open attribute", where);
    H5Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (!type) fail("cannot read the type of attribute", where);
    if (H5Tget_class(type.get()) != H5T_STRING)
        throw std::runtime_error("HDF5: attribute '" + where + "' in file '" + path_.string() +
                                 "' is not a string");
    const htri_t is_vlen = H5Tis_variable_str(type.get());
    if (is_vlen < 0) fail("cannot read the type of attribute", where);
    if (is_vlen > 0) {
        H5Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
        if (!mtype || H5Tset_size(mtype.get(), H5T_VARIABLE) < 0) fail("cannot read attribute", where);
        char* raw = nullptr;
        if (H5Aread(attr.get(), mtype.get(), &raw) < 0) fail("cannot read attribute", where);
        std::string out = raw != nullptr ? raw : "";
        H5Handle space(H5Aget_space(attr.get()), H5Sclose);
#if H5_VERSION_GE(1, 12, 0)
        H5Treclaim(mtype.get(), space.get(), H5P_DEFAULT, &raw);
#else
        H5Dvlen_reclaim(mtype.get(), space.get(), H5P_DEFAULT, &raw);
#endif
        return out;
    }
    const std::size_t size = H5Tget_size(type.get());
    std::string buf(size, '\0');
    if (size > 0 && H5Aread(attr.get(), type.get(), buf.data()) < 0) fail("cannot read attribute", where);
    buf.resize(std::min(buf.find('\0'), buf.size()));
    return buf;
}

void H5File::read_numeric_attribute_as(std::string_view object_path, std::string_view name, NumKind kind,
                                       void* value) const {
    ApiGuard guard;
    const std::string p = normalise(object_path);
    const std::string n(name);
    const std::string where = p + "@" + n;
    H5Handle obj = open_object(p);
    H5Handle attr(H5Aopen(obj.get(), n.c_str(), H5P_DEFAULT), H5Aclose);
    if (!attr) fail("cannot open attribute", where);
    H5Handle type(H5Aget_type(attr.get()), H5Tclose);
    H5Handle space(H5Aget_space(attr.get()), H5Sclose);
    if (!type || !space) fail("cannot read the type of attribute", where);
    const H5T_class_t cls = H5Tget_class(type.get());
    if ((cls != H5T_INTEGER && cls != H5T_FLOAT) || H5Sget_simple_extent_npoints(space.get()) != 1)
        throw std::runtime_error("HDF5: attribute '" + where + "' in file '" + path_.string() +
                                 "' is not a numeric scalar");
    const hid_t mtype = kind == NumKind::f64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
    if (H5Aread(attr.get(), mtype, value) < 0) fail("cannot read attribute", where);
}

double H5File::read_numeric_attribute(std::string_view object_path, std::string_view name) const {
    double v = 0;
    read_numeric_attribute_as(object_path, name, NumKind::f64, &v);
    return v;
}

std::int64_t H5File::read_integer_attribute(std::string_view object_path, std::string_view name) const {
    std::int64_t v = 0;
    read_numeric_attribute_as(object_path, name, NumKind::i64, &v);
    return v;
}

}  // namespace gmdem::io
