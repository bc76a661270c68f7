#include "engine/io/result_file.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <exception>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "engine/version.hpp"

namespace gmdem::io {
namespace {

constexpr std::array<std::string_view, 4> kReservedRootAttributes = {"format", "format_version",
                                                                     "engine_version", "summary_json"};

std::vector<std::string> split(std::string_view s, char sep) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (true) {
        const std::size_t j = s.find(sep, i);
        out.emplace_back(s.substr(i, j == std::string_view::npos ? std::string_view::npos : j - i));
        if (j == std::string_view::npos) break;
        i = j + 1;
    }
    return out;
}

// Unit tokens a column name may end with, and how they are written.
std::string unit_token(std::string_view t) {
    static constexpr std::array<std::string_view, 38> kUnits = {
        "s",   "ms",  "us",  "min", "h",  "m",   "mm", "um",  "nm",  "km",   "N",      "kN", "mN",
        "Pa",  "kPa", "MPa", "GPa", "J",  "mJ",  "kJ", "W",   "kg",  "g",    "K",      "C",  "deg",
        "rad", "Hz",  "m2",  "mm2", "m3", "mm3", "Nm", "Nmm", "m_s", "mm_s", "mm_min", "1"};
    if (t == "percent") return "%";
    for (const auto u : kUnits)
        if (u == t) return std::string(u);
    return {};
}

std::string snapshot_group(std::size_t index) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "/snapshots/%04zu", index);
    return buf;
}

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::vector<std::pair<std::string, const nlohmann::json*>>& out) {
    if (j.is_object() && (prefix.empty() || !j.empty())) {
        for (auto it = j.begin(); it != j.end(); ++it)
            flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else {
        out.emplace_back(prefix, &j);
    }
}

template <class T>
void require_size(const std::vector<T>& v, std::size_t n, const char* field, bool optional) {
    if (v.size() == n || (optional && v.empty())) return;
    throw std::invalid_argument("result file: Snapshot." + std::string(field) + " has " +
                                std::to_string(v.size()) + " entries, expected " + std::to_string(n) +
                                (optional ? " (or none)" : ""));
}

}  // namespace

// --------------------------------------------------------------------------------------------- CurveTable

CurveTable CurveTable::from_json(const nlohmann::json& curve) {
    if (!curve.is_object() || !curve.contains("columns") || !curve["columns"].is_array())
        throw std::invalid_argument("curve JSON: expected an object with a \"columns\" array");
    CurveTable t;
    for (const auto& c : curve["columns"]) {
        if (!c.is_string()) throw std::invalid_argument("curve JSON: every column name must be a string");
        t.columns.push_back(c.get<std::string>());
    }
    if (curve.contains("rows")) {
        const auto& rows = curve["rows"];
        if (!rows.is_array()) throw std::invalid_argument("curve JSON: \"rows\" must be an array");
        t.rows.reserve(rows.size());
        for (std::size_t i = 0; i < rows.size(); ++i) {
            const auto& r = rows[i];
            if (!r.is_array() || r.size() != t.columns.size())
                throw std::invalid_argument("curve JSON: row " + std::to_string(i) + " must be an array of " +
                                            std::to_string(t.columns.size()) + " numbers");
            std::vector<double> row;
            row.reserve(r.size());
            for (const auto& v : r) {
                if (v.is_number())
                    row.push_back(v.get<double>());
                else if (v.is_null())
                    row.push_back(std::numeric_limits<double>::quiet_NaN());
                else
                    throw std::invalid_argument("curve JSON: row " + std::to_string(i) +
                                                " holds a non-number");
            }
            t.rows.push_back(std::move(row));
        }
    }
    return t;
}

nlohmann::json CurveTable::to_json() const {
    return nlohmann::json{{"columns", columns}, {"rows", rows}};
}

std::vector<double> CurveTable::column(std::size_t j) const {
    std::vector<double> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(j < r.size() ? r[j] : std::numeric_limits<double>::quiet_NaN());
    return out;
}

std::string units_from_column_name(std::string_view column) {
    const auto tokens = split(column, '_');
    const std::size_t n = tokens.size();
    if (n < 2) return {};
    // <quantity>_<a>_per_<b>  ->  a/b
    if (n >= 4 && tokens[n - 2] == "per") {
        const std::string a = unit_token(tokens[n - 3]), b = unit_token(tokens[n - 1]);
        if (!a.empty() && !b.empty()) return a + "/" + b;
    }
    // <quantity>_kg_m3  ->  kg/m3
    if (n >= 3 && tokens[n - 2] == "kg" && tokens[n - 1] == "m3") return "kg/m3";
    return unit_token(tokens[n - 1]);
}

// ----------------------------------------------------------------------------------------- the writer

ResultFileWriter::ResultFileWriter(std::filesystem::path h5_path)
    : h5_path_(std::move(h5_path)), uncaught_at_start_(std::uncaught_exceptions()) {
    file_.emplace(H5File::create(temporary_h5_path()));
    file_->write_attribute("/", "format", kResultFormat);
    file_->write_attribute("/", "format_version", kResultFormatVersion);
    file_->write_attribute("/", "engine_version", gmdem::engine_version());
    file_->create_group("/curve");
    file_->write_attribute("/curve", "columns", "[]");
    file_->write_attribute("/curve", "row_count", std::uint64_t{0});
    file_->create_group("/snapshots");
    file_->write_attribute("/snapshots", "count", std::uint64_t{0});
}

ResultFileWriter::~ResultFileWriter() {
    // Destroyed while an exception unwinds: the job failed, and its results are not results.
    if (std::uncaught_exceptions() > uncaught_at_start_) {
        discard();
        return;
    }
    try {
        close();
    } catch (const std::exception&) {
        discard();
    }
}

std::filesystem::path ResultFileWriter::temporary_h5_path() const {
    std::filesystem::path p = h5_path_;
    p += std::string(kTemporarySuffix);
    return p;
}

void ResultFileWriter::discard() noexcept {
    try {
        file_.reset();
    } catch (...) {
    }
    std::error_code ec;
    std::filesystem::remove(temporary_h5_path(), ec);
}

std::filesystem::path ResultFileWriter::xdmf_path() const {
    std::filesystem::path p = h5_path_;
    p.replace_extension(".xdmf");
    return p;
}

std::vector<std::string> ResultFileWriter::artifact_names() const {
    return {h5_path_.filename().string(), xdmf_path().filename().string()};
}

void ResultFileWriter::write_attributes(const nlohmann::json& flat_metadata) {
    if (!file_) throw std::logic_error("result file: write_attributes after close");
    if (!flat_metadata.is_object())
        throw std::invalid_argument("result file: metadata must be a JSON object");
    if (attributes_written_) throw std::logic_error("result file: write_attributes called twice");
    file_->write_attribute("/", "summary_json", flat_metadata.dump());
    std::vector<std::pair<std::string, const nlohmann::json*>> flat;
    flatten(flat_metadata, "", flat);
    for (const auto& [key, value] : flat) {
        if (key.empty() || std::find(kReservedRootAttributes.begin(), kReservedRootAttributes.end(), key) !=
                               kReservedRootAttributes.end())
            continue;
        const nlohmann::json& v = *value;
        if (v.is_null()) continue;
        if (v.is_boolean())
            file_->write_attribute("/", key, v.get<bool>());
        else if (v.is_number_unsigned())
            file_->write_attribute("/", key, v.get<std::uint64_t>());
        else if (v.is_number_integer())
            file_->write_attribute("/", key, v.get<std::int64_t>());
        else if (v.is_number())
            file_->write_attribute("/", key, v.get<double>());
        else if (v.is_string())
            file_->write_attribute("/", key, v.get<std::string>());
        else
            file_->write_attribute("/", key, v.dump());  // arrays, empty objects
    }
    attributes_written_ = true;
}

void ResultFileWriter::write_curve(const CurveTable& curve) {
    if (!file_) throw std::logic_error("result file: write_curve after close");
    if (curve_written_) throw std::logic_error("result file: write_curve called twice");
    for (std::size_t j = 0; j < curve.columns.size(); ++j) {
        const std::string& c = curve.columns[j];
        if (c.empty() || c.find('/') != std::string::npos || c == "." || c == "..")
            throw std::invalid_argument("result file: curve column " + std::to_string(j) +
                                        " has a bad name '" + c + "'");
        for (std::size_t k = 0; k < j; ++k)
            if (curve.columns[k] == c)
                throw std::invalid_argument("result file: curve column '" + c + "' appears twice");
    }
    for (std::size_t i = 0; i < curve.rows.size(); ++i)
        if (curve.rows[i].size() != curve.columns.size())
            throw std::invalid_argument("result file: curve row " + std::to_string(i) + " has " +
                                        std::to_string(curve.rows[i].size()) + " values for " +
                                        std::to_string(curve.columns.size()) + " columns");
    for (std::size_t j = 0; j < curve.columns.size(); ++j) {
        const std::string path = "/curve/" + curve.columns[j];
        file_->write_dataset(path, curve.column(j));
        file_->write_attribute(path, "units", units_from_column_name(curve.columns[j]));
    }
    file_->write_attribute("/curve", "columns", nlohmann::json(curve.columns).dump());
    file_->write_attribute("/curve", "row_count", static_cast<std::uint64_t>(curve.rows.size()));
    curve_written_ = true;
}

void ResultFileWriter::add_snapshot(const Snapshot& s) {
    if (!file_) throw std::logic_error("result file: add_snapshot after close");
    const std::size_t n = s.x.size();
    const std::size_t m = s.bond_i.size();
    require_size(s.y, n, "y", false);
    require_size(s.z, n, "z", false);
    require_size(s.radius, n, "radius", false);
    require_size(s.ux, n, "ux", true);
    require_size(s.uy, n, "uy", true);
    require_size(s.uz, n, "uz", true);
    require_size(s.tag, n, "tag", true);
    require_size(s.bond_j, m, "bond_j", false);
    require_size(s.bond_normal_force_N, m, "bond_normal_force_N", true);
    require_size(s.bond_shear_force_N, m, "bond_shear_force_N", true);
    require_size(s.bond_broken, m, "bond_broken", true);
    if (s.ux.empty() != s.uy.empty() || s.ux.empty() != s.uz.empty())
        throw std::invalid_argument("result file: Snapshot.ux, uy, uz must be all given or all empty");
    for (std::size_t k = 0; k < m; ++k)
        if (s.bond_i[k] >= n || s.bond_j[k] >= n)
            throw std::invalid_argument("result file: Snapshot bond " + std::to_string(k) + " (" +
                                        std::to_string(s.bond_i[k]) + ", " + std::to_string(s.bond_j[k]) +
                                        ") refers past the " + std::to_string(n) + " particles");

    const std::string g = snapshot_group(snapshots_.size());
    file_->create_group(g);

    std::vector<double> xyz(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        xyz[3 * i] = s.x[i];
        xyz[3 * i + 1] = s.y[i];
        xyz[3 * i + 2] = s.z[i];
    }
    file_->write_dataset(g + "/positions", xyz, n, 3);
    file_->write_attribute(g + "/positions", "units", "m");
    for (std::size_t i = 0; i < n && !s.ux.empty(); ++i) {
        xyz[3 * i] = s.ux[i];
        xyz[3 * i + 1] = s.uy[i];
        xyz[3 * i + 2] = s.uz[i];
    }
    if (s.ux.empty()) std::fill(xyz.begin(), xyz.end(), 0.0);
    file_->write_dataset(g + "/displacement", xyz, n, 3);
    file_->write_attribute(g + "/displacement", "units", "m");
    file_->write_dataset(g + "/radius", s.radius);
    file_->write_attribute(g + "/radius", "units", "m");
    file_->write_dataset(g + "/tag", s.tag.empty() ? std::vector<std::uint8_t>(n, 0) : s.tag);

    std::vector<std::uint32_t> bonds(2 * m);
    for (std::size_t k = 0; k < m; ++k) {
        bonds[2 * k] = s.bond_i[k];
        bonds[2 * k + 1] = s.bond_j[k];
    }
    file_->write_dataset(g + "/bonds", bonds, m, 2);
    const std::vector<float> zeros_f(s.bond_normal_force_N.empty() || s.bond_shear_force_N.empty() ? m : 0,
                                     0.0f);
    file_->write_dataset(g + "/bond_normal_force_N",
                         s.bond_normal_force_N.empty() ? zeros_f : s.bond_normal_force_N);
    file_->write_attribute(g + "/bond_normal_force_N", "units", "N");
    file_->write_dataset(g + "/bond_shear_force_N",
                         s.bond_shear_force_N.empty() ? zeros_f : s.bond_shear_force_N);
    file_->write_attribute(g + "/bond_shear_force_N", "units", "N");
    file_->write_dataset(g + "/bond_broken",
                         s.bond_broken.empty() ? std::vector<std::uint8_t>(m, 0) : s.bond_broken);

    file_->write_attribute(g, "time_s", s.time_s);
    file_->write_attribute(g, "strain", s.strain);
    file_->write_attribute(g, "displacement_m", s.displacement_m);
    file_->write_attribute(g, "label", s.label);
    file_->write_attribute(g, "particle_count", static_cast<std::uint64_t>(n));
    file_->write_attribute(g, "bond_count", static_cast<std::uint64_t>(m));

    snapshots_.push_back({g, s.time_s, s.strain, s.displacement_m, n, m, s.label});
    file_->write_attribute("/snapshots", "count", static_cast<std::uint64_t>(snapshots_.size()));
    if (n > 0 && particle_counts_.insert(n).second) {
        std::vector<std::uint32_t> ids(n);
        std::iota(ids.begin(), ids.end(), 0u);
        file_->write_dataset("/xdmf/point_ids_" + std::to_string(n), ids);
    }
    file_->flush();  // a crash later still leaves the snapshots written so far readable
}

XdmfSeries ResultFileWriter::xdmf_series() const {
    XdmfSeries series;
    series.h5_file_name = h5_path_.filename().string();
    series.name = "snapshots";
    for (std::size_t k = 0; k < snapshots_.size(); ++k) {
        const SnapshotRecord& r = snapshots_[k];
        if (r.particles == 0) continue;  // nothing to show; an empty grid upsets readers
        XdmfStep step;
        step.name = "snapshot_" + r.group.substr(r.group.rfind('/') + 1);
        step.time_s = r.time_s;
        step.information = {{"label", r.label},
                            {"strain", nlohmann::json(r.strain).dump()},
                            {"displacement_m", nlohmann::json(r.displacement_m).dump()}};
        const std::uint64_t n = r.particles, m = r.bonds;
        const XdmfArray positions{r.group + "/positions", {n, 3}, H5Type::f64};

        XdmfGrid particles;
        particles.name = "particles";
        particles.topology = XdmfTopology::polyvertex;
        particles.connectivity = {"/xdmf/point_ids_" + std::to_string(n), {n}, H5Type::u32};
        particles.geometry_xyz = positions;
        particles.attributes = {
            {"radius", XdmfCenter::node, XdmfValueKind::scalar, {r.group + "/radius", {n}, H5Type::f64}},
            {"displacement",
             XdmfCenter::node,
             XdmfValueKind::vector,
             {r.group + "/displacement", {n, 3}, H5Type::f64}},
            {"tag", XdmfCenter::node, XdmfValueKind::scalar, {r.group + "/tag", {n}, H5Type::u8}},
        };
        step.grids.push_back(std::move(particles));

        if (m > 0) {
            XdmfGrid bonds;
            bonds.name = "bonds";
            bonds.topology = XdmfTopology::polyline;
            bonds.connectivity = {r.group + "/bonds", {m, 2}, H5Type::u32};
            bonds.geometry_xyz = positions;
            bonds.attributes = {
                {"bond_normal_force_N",
                 XdmfCenter::cell,
                 XdmfValueKind::scalar,
                 {r.group + "/bond_normal_force_N", {m}, H5Type::f32}},
                {"bond_shear_force_N",
                 XdmfCenter::cell,
                 XdmfValueKind::scalar,
                 {r.group + "/bond_shear_force_N", {m}, H5Type::f32}},
                {"bond_broken",
                 XdmfCenter::cell,
                 XdmfValueKind::scalar,
                 {r.group + "/bond_broken", {m}, H5Type::u8}},
            };
            step.grids.push_back(std::move(bonds));
        }
        series.steps.push_back(std::move(step));
    }
    return series;
}

void ResultFileWriter::close() {
    if (!file_) return;
    try {
        H5File file = std::move(*file_);
        file_.reset();
        file.close();
    } catch (...) {
        discard();
        throw;
    }
    std::error_code ec;
    std::filesystem::rename(temporary_h5_path(), h5_path_, ec);
    if (ec) {
        discard();
        throw std::runtime_error("result file: cannot rename '" + temporary_h5_path().string() + "' to '" +
                                 h5_path_.string() + "': " + ec.message());
    }
    try {
        write_xdmf_file(xdmf_path(), xdmf_series());
    } catch (...) {
        std::filesystem::remove(h5_path_, ec);  // no result.h5 without its sidecar: the pair or nothing
        throw;
    }
}

// ---------------------------------------------------------------------------------------------- reading

CurveTable read_curve(const H5File& file) {
    CurveTable t;
    if (!file.is_group("/curve"))
        throw std::runtime_error("result file '" + file.path().string() + "' has no /curve");
    const nlohmann::json cols = nlohmann::json::parse(file.read_string_attribute("/curve", "columns"));
    std::vector<std::vector<double>> data;
    for (const auto& c : cols) {
        t.columns.push_back(c.get<std::string>());
        data.push_back(file.read_dataset<double>("/curve/" + t.columns.back()));
    }
    const std::size_t rows = data.empty() ? 0 : data.front().size();
    t.rows.assign(rows, std::vector<double>(t.columns.size()));
    for (std::size_t j = 0; j < data.size(); ++j) {
        if (data[j].size() != rows)
            throw std::runtime_error("result file '" + file.path().string() + "': curve column '" +
                                     t.columns[j] + "' has " + std::to_string(data[j].size()) +
                                     " rows, not " + std::to_string(rows));
        for (std::size_t i = 0; i < rows; ++i) t.rows[i][j] = data[j][i];
    }
    return t;
}

std::vector<std::string> check_result_file(const std::filesystem::path& h5_path) {
    std::vector<std::string> problems;
    try {
        const H5File f = H5File::open_read_only(h5_path);
        for (const auto name : kReservedRootAttributes)
            if (name != "summary_json" && !f.has_attribute("/", name))
                problems.push_back("root attribute '" + std::string(name) + "' is missing");
        if (f.has_attribute("/", "format") && f.read_string_attribute("/", "format") != kResultFormat)
            problems.push_back("root attribute 'format' is not '" + std::string(kResultFormat) + "'");
        if (f.has_attribute("/", "summary_json")) {
            try {
                const auto summary = nlohmann::json::parse(f.read_string_attribute("/", "summary_json"));
                if (!summary.is_object())
                    problems.push_back("root attribute 'summary_json' is not a JSON object");
            } catch (const nlohmann::json::exception& e) {
                problems.push_back(std::string("root attribute 'summary_json' is not JSON: ") + e.what());
            }
        }
        try {
            const CurveTable curve = read_curve(f);
            if (f.read_integer_attribute("/curve", "row_count") !=
                static_cast<std::int64_t>(curve.rows.size()))
                problems.push_back("curve: attribute row_count does not match the columns' length");
        } catch (const std::exception& e) {
            problems.push_back(std::string("curve: ") + e.what());
        }
        if (!f.is_group("/snapshots")) {
            problems.push_back("group /snapshots is missing");
            return problems;
        }
        const auto names = f.list("/snapshots");
        for (const auto& name : names) {
            const std::string g = "/snapshots/" + name;
            const auto shape_is = [&](const std::string& ds, H5Type type, std::vector<std::uint64_t> shape) {
                if (!f.is_dataset(g + "/" + ds)) {
                    problems.push_back(g + "/" + ds + " is missing");
                    return false;
                }
                const DatasetInfo info = f.dataset_info(g + "/" + ds);
                if (info.type != type || info.shape != shape) {
                    problems.push_back(g + "/" + ds + " has the wrong type or shape");
                    return false;
                }
                return true;
            };
            if (!f.is_dataset(g + "/positions") || !f.is_dataset(g + "/bonds")) {
                problems.push_back(g + " lacks positions or bonds");
                continue;
            }
            const auto pshape = f.dataset_info(g + "/positions").shape;
            const auto bshape = f.dataset_info(g + "/bonds").shape;
            if (pshape.size() != 2 || bshape.size() != 2) {
                problems.push_back(g + ": positions or bonds is not 2-D");
                continue;
            }
            const std::uint64_t n = pshape[0], m = bshape[0];
            shape_is("positions", H5Type::f64, {n, 3});
            shape_is("displacement", H5Type::f64, {n, 3});
            shape_is("radius", H5Type::f64, {n});
            shape_is("tag", H5Type::u8, {n});
            const bool bonds_ok = shape_is("bonds", H5Type::u32, {m, 2});
            shape_is("bond_normal_force_N", H5Type::f32, {m});
            shape_is("bond_shear_force_N", H5Type::f32, {m});
            shape_is("bond_broken", H5Type::u8, {m});
            for (const char* a : {"time_s", "strain", "displacement_m", "label"})
                if (!f.has_attribute(g, a)) problems.push_back(g + " lacks attribute " + a);
            if (bonds_ok) {
                const auto b = f.read_dataset<std::uint32_t>(g + "/bonds");
                if (std::any_of(b.begin(), b.end(), [n](std::uint32_t i) { return i >= n; }))
                    problems.push_back(g + "/bonds refers past the " + std::to_string(n) + " particles");
            }
        }
        if (!names.empty()) {
            std::filesystem::path x = h5_path;
            x.replace_extension(".xdmf");
            if (!std::filesystem::exists(x))
                problems.push_back("the XDMF sidecar " + x.string() + " is missing");
        }
    } catch (const std::exception& e) {
        problems.push_back(e.what());
    }
    return problems;
}

}  // namespace gmdem::io
