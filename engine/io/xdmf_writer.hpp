#pragma once
// XDMF 3 sidecar: the XML that tells ParaView ("Xdmf3ReaderS", "XDMF Reader") how to read arrays that live
// in an HDF5 file. It describes a temporal collection of steps; each step is a spatial collection of
// unstructured grids (here: the particles as Polyvertex, the bonds as 2-node Polylines) whose topology,
// XYZ geometry and attributes all point into the HDF5 file with paths relative to the XDMF file
// ("result.h5:/snapshots/0000/positions"), so the folder can be moved.
//
// Types follow the XDMF DataItem rules: NumberType Float/Int/UInt/UChar with Precision in bytes
// (f64 -> Float 8, f32 -> Float 4, i32 -> Int 4, u32 -> UInt 4, u8 -> UChar 1).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/hdf5_file.hpp"

namespace gmdem::io {

// One HDF5 dataset as XDMF sees it: its path inside the .h5, its shape and element type.
struct XdmfArray {
    std::string h5_path;              // absolute path inside the HDF5 file, e.g. "/snapshots/0000/radius"
    std::vector<std::uint64_t> dims;  // the dataset's shape (XDMF Dimensions="rows cols")
    H5Type type = H5Type::f64;
};

enum class XdmfCenter { node, cell };
enum class XdmfValueKind { scalar, vector };

struct XdmfAttribute {
    std::string name;
    XdmfCenter center = XdmfCenter::node;
    XdmfValueKind kind = XdmfValueKind::scalar;  // vector: dims {n, 3}
    XdmfArray data;
};

enum class XdmfTopology { polyvertex, polyline };

// An unstructured grid. NumberOfElements is connectivity.dims[0]; NodesPerElement is connectivity.dims[1]
// (1 for a 1-D connectivity array).
struct XdmfGrid {
    std::string name;
    XdmfTopology topology = XdmfTopology::polyvertex;
    XdmfArray connectivity;  // u32/i32 point indices, 0-based
    XdmfArray geometry_xyz;  // dims {points, 3}
    std::vector<XdmfAttribute> attributes;
};

struct XdmfStep {
    std::string name;  // e.g. "snapshot_0000"
    double time_s = 0;
    std::vector<std::pair<std::string, std::string>> information;  // <Information Name= Value=/> entries
    std::vector<XdmfGrid> grids;
};

struct XdmfSeries {
    std::string h5_file_name;  // relative to the XDMF file, normally just "result.h5"
    std::string name = "gmdem";
    std::vector<XdmfStep> steps;  // in time order
};

// The XML text. Throws std::invalid_argument on a malformed description (bad dims, 'other' type).
std::string xdmf_document(const XdmfSeries& series);

// Writes xdmf_document(series) to xdmf_path (via a temporary file and a rename). Throws
// std::runtime_error naming the path on an I/O failure.
void write_xdmf_file(const std::filesystem::path& xdmf_path, const XdmfSeries& series);

// XDMF's NumberType and Precision for an element type: {"Float", 8}, {"UInt", 4}, {"UChar", 1}, ...
std::pair<const char*, int> xdmf_number_type(H5Type type);

}  // namespace gmdem::io
