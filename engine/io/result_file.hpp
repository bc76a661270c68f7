#pragma once
// A job's result.h5 (bulk arrays: the recorded curve and particle/bond snapshots) and its XDMF sidecar
// result.xdmf, which ParaView opens ("Xdmf3ReaderS" or "XDMF Reader"): particles as points with radius,
// displacement and tag; bonds as 2-node lines coloured by bond_normal_force_N (the force network).
//
// Layout (format "gmdem-result", format_version 1; every numeric array is little-endian):
//   /                          attributes: format = "gmdem-result", format_version = 1, engine_version,
//                              summary_json (the metadata JSON given to write_attributes, as text) and one
//                              attribute per flattened metadata key ("metrics.peak_force_N"): numbers as
//                              f64 (integers as i64/u64), strings as strings, booleans as u8, arrays as
//                              JSON text; nulls are skipped
//   /curve                     attributes: columns = JSON array of the column names in order, row_count
//   /curve/<column>            f64 [rows]; attribute units, from the name's suffix ("force_N" -> "N",
//                              "speed_mm_per_s" -> "mm/s"; "" when the name has no known unit suffix)
//   /snapshots                 attribute count
//   /snapshots/NNNN            (0000, 0001, ... in add order) attributes time_s, strain, displacement_m,
//                              label, particle_count, bond_count
//     positions                f64 [N x 3]  m
//     displacement             f64 [N x 3]  m, from the start of the test
//     radius                   f64 [N]      m
//     tag                      u8  [N]
//     bonds                    u32 [M x 2]  particle indices of every bond, broken ones included
//     bond_normal_force_N      f32 [M]      N (tension positive, as the engine reports it)
//     bond_shear_force_N       f32 [M]      N (magnitude)
//     bond_broken              u8  [M]      1 = broken
//   /xdmf/point_ids_<N>        u32 [N] = 0..N-1: the Polyvertex connectivity result.xdmf uses
// Arrays above 64 KiB are chunked and compressed (shuffle + deflate 4); see hdf5_file.hpp.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/hdf5_file.hpp"
#include "engine/io/xdmf_writer.hpp"

namespace gmdem::io {

inline constexpr const char* kResultFormat = "gmdem-result";
inline constexpr int kResultFormatVersion = 1;

// The recorded curve, row-major: rows[i][j] is column j at record i (the same shape as RunOutcome::curve,
// {"columns": [...], "rows": [[...], ...]}). Every row has columns.size() values.
struct CurveTable {
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows;

    static CurveTable from_json(const nlohmann::json& curve);  // throws std::invalid_argument if malformed
    nlohmann::json to_json() const;
    std::vector<double> column(std::size_t j) const;
};

// One particle/bond state. N = x.size(); M = bond_i.size().
// Required: x, y, z, radius of size N; bond_i, bond_j of size M with indices < N.
// Optional (empty = all zeros): ux, uy, uz, tag (size N); bond forces, bond_broken (size M).
struct Snapshot {
    double time_s = 0;
    double strain = 0;               // D6693 strain (tensile), 0 for puncture
    double displacement_m = 0;       // grip or probe travel
    std::vector<double> x, y, z;     // positions, m
    std::vector<double> ux, uy, uz;  // displacement from start, m
    std::vector<double> radius;      // m
    std::vector<std::uint8_t> tag;
    std::vector<std::uint32_t> bond_i, bond_j;
    std::vector<float> bond_normal_force_N, bond_shear_force_N;
    std::vector<std::uint8_t> bond_broken;
    std::string label;  // e.g. "strain 0.06"
};

// Files being written carry this suffix until complete; artifact listings never show them.
inline constexpr std::string_view kTemporarySuffix = ".tmp";

// Unit of a curve column from its name's suffix: "force_N" -> "N", "time_s" -> "s", "strain" -> "".
std::string units_from_column_name(std::string_view column);

// Writes result.h5 and, on close(), result.xdmf next to it (same stem). Call in any order:
// write_attributes and write_curve at most once each, add_snapshot any number of times, then close().
// Until close() completes, the file is written as result.h5.tmp (temporary_suffix()), and only a complete
// file is renamed to result.h5, so no reader ever sees half a file: a close() that fails (a full disk), or
// a writer destroyed while an exception unwinds (the job failed), removes what it wrote. Otherwise the
// destructor closes (errors swallowed). Every failure throws: std::invalid_argument for bad input (naming
// the field), std::runtime_error for I/O.
class ResultFileWriter {
  public:
    explicit ResultFileWriter(std::filesystem::path h5_path);  // creates/truncates the file
    ResultFileWriter(const ResultFileWriter&) = delete;
    ResultFileWriter& operator=(const ResultFileWriter&) = delete;
    ~ResultFileWriter();

    void write_attributes(const nlohmann::json& flat_metadata);  // an object; nested objects are flattened
    void write_curve(const CurveTable& curve);
    void add_snapshot(const Snapshot& snapshot);
    void close();  // writes the XDMF sidecar and closes the .h5; a second call does nothing

    const std::filesystem::path& h5_path() const { return h5_path_; }
    std::filesystem::path temporary_h5_path() const;  // where the file is written until close()
    std::filesystem::path xdmf_path() const;          // h5_path with extension .xdmf
    std::size_t snapshot_count() const { return snapshots_.size(); }
    // File names (no folder) this writer produces: {"result.h5", "result.xdmf"}, for RunOutcome::artifacts.
    std::vector<std::string> artifact_names() const;

  private:
    struct SnapshotRecord {
        std::string group;
        double time_s, strain, displacement_m;
        std::uint64_t particles, bonds;
        std::string label;
    };
    XdmfSeries xdmf_series() const;

    void discard() noexcept;  // closes and removes the temporary file, if any

    std::filesystem::path h5_path_;
    std::optional<H5File> file_;
    int uncaught_at_start_ = 0;  // std::uncaught_exceptions() when constructed
    std::vector<SnapshotRecord> snapshots_;
    std::set<std::uint64_t> particle_counts_;
    bool curve_written_ = false;
    bool attributes_written_ = false;
};

// Reading back (the server checks files before it streams them; tests read everything).
CurveTable read_curve(const H5File& file);  // columns in the stored order
// Problems with a result file's layout, one sentence each; empty when it follows the layout above
// (root attributes, curve columns of equal length, every snapshot's datasets with consistent shapes and
// types, bond indices in range, the .xdmf sidecar present when there are snapshots).
std::vector<std::string> check_result_file(const std::filesystem::path& h5_path);

}  // namespace gmdem::io
