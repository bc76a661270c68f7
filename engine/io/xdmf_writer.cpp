#include "engine/io/xdmf_writer.hpp"

#include <charconv>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace gmdem::io {
namespace {

std::string escape_xml(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (const char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            case '\n':
                out += "&#10;";
                break;
            case '\r':
                out += "&#13;";
                break;
            case '\t':
                out += "&#9;";
                break;
            default:
                // Other control characters are not allowed in XML 1.0; drop them.
                if (static_cast<unsigned char>(c) >= 0x20) out += c;
        }
    }
    return out;
}

std::string format_double(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string dims_text(const XdmfArray& a) {
    std::string out;
    for (const auto d : a.dims) {
        if (!out.empty()) out += ' ';
        out += std::to_string(d);
    }
    return out;
}

class Xml {
  public:
    void line(int depth, const std::string& text) {
        out_.append(static_cast<std::size_t>(depth) * 2, ' ');
        out_ += text;
        out_ += '\n';
    }
    std::string take() { return std::move(out_); }

  private:
    std::string out_;
};

void data_item(Xml& xml, int depth, const std::string& h5_file, const XdmfArray& a, const std::string& what) {
    if (a.dims.empty() || a.dims.size() > 2)
        throw std::invalid_argument("XDMF: " + what + " '" + a.h5_path + "' must be 1-D or 2-D");
    if (a.h5_path.empty() || a.h5_path.front() != '/')
        throw std::invalid_argument("XDMF: " + what + " path '" + a.h5_path + "' must be absolute");
    const auto [number_type, precision] = xdmf_number_type(a.type);
    xml.line(depth, "<DataItem Format=\"HDF\" NumberType=\"" + std::string(number_type) + "\" Precision=\"" +
                        std::to_string(precision) + "\" Dimensions=\"" + dims_text(a) + "\">" +
                        escape_xml(h5_file) + ":" + escape_xml(a.h5_path) + "</DataItem>");
}

void grid(Xml& xml, int depth, const std::string& h5_file, const XdmfGrid& g) {
    const XdmfArray& conn = g.connectivity;
    if (conn.dims.empty() || conn.dims.size() > 2)
        throw std::invalid_argument("XDMF: grid '" + g.name + "': connectivity must be 1-D or 2-D");
    if (conn.type != H5Type::u32 && conn.type != H5Type::i32)
        throw std::invalid_argument("XDMF: grid '" + g.name + "': connectivity must be u32 or i32");
    if (g.geometry_xyz.dims.size() != 2 || g.geometry_xyz.dims[1] != 3)
        throw std::invalid_argument("XDMF: grid '" + g.name + "': geometry must be points x 3");
    const std::uint64_t elements = conn.dims[0];
    const std::uint64_t nodes_per_element = conn.dims.size() == 2 ? conn.dims[1] : 1;
    const char* topology = g.topology == XdmfTopology::polyvertex ? "Polyvertex" : "Polyline";

    xml.line(depth, "<Grid Name=\"" + escape_xml(g.name) + "\" GridType=\"Uniform\">");
    xml.line(depth + 1, std::string("<Topology TopologyType=\"") + topology + "\" NumberOfElements=\"" +
                            std::to_string(elements) + "\" NodesPerElement=\"" +
                            std::to_string(nodes_per_element) + "\">");
    data_item(xml, depth + 2, h5_file, conn, "connectivity");
    xml.line(depth + 1, "</Topology>");
    xml.line(depth + 1, "<Geometry GeometryType=\"XYZ\">");
    data_item(xml, depth + 2, h5_file, g.geometry_xyz, "geometry");
    xml.line(depth + 1, "</Geometry>");
    for (const auto& a : g.attributes) {
        const std::uint64_t expected = a.center == XdmfCenter::node ? g.geometry_xyz.dims[0] : elements;
        if (a.data.dims.empty() || a.data.dims[0] != expected)
            throw std::invalid_argument(
                "XDMF: attribute '" + a.name + "' of grid '" + g.name + "' has " +
                (a.data.dims.empty() ? std::string("no") : std::to_string(a.data.dims[0])) +
                " rows, expected " + std::to_string(expected));
        if (a.kind == XdmfValueKind::vector && (a.data.dims.size() != 2 || a.data.dims[1] != 3))
            throw std::invalid_argument("XDMF: vector attribute '" + a.name + "' must be n x 3");
        xml.line(depth + 1, "<Attribute Name=\"" + escape_xml(a.name) + "\" AttributeType=\"" +
                                (a.kind == XdmfValueKind::scalar ? "Scalar" : "Vector") + "\" Center=\"" +
                                (a.center == XdmfCenter::node ? "Node" : "Cell") + "\">");
        data_item(xml, depth + 2, h5_file, a.data, "attribute");
        xml.line(depth + 1, "</Attribute>");
    }
    xml.line(depth, "</Grid>");
}

}  // namespace

std::pair<const char*, int> xdmf_number_type(H5Type type) {
    switch (type) {
        case H5Type::f64:
            return {"Float", 8};
        case H5Type::f32:
            return {"Float", 4};
        case H5Type::i32:
            return {"Int", 4};
        case H5Type::u32:
            return {"UInt", 4};
        case H5Type::u8:
            return {"UChar", 1};
        case H5Type::other:
            break;
    }
    throw std::invalid_argument("XDMF: element type 'other' has no NumberType");
}

std::string xdmf_document(const XdmfSeries& series) {
    Xml xml;
    xml.line(0, "<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    xml.line(0, "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">");
    xml.line(1, "<Domain>");
    xml.line(2, "<Grid Name=\"" + escape_xml(series.name) +
                    "\" GridType=\"Collection\" CollectionType=\"Temporal\">");
    for (const auto& step : series.steps) {
        xml.line(3, "<Grid Name=\"" + escape_xml(step.name) +
                        "\" GridType=\"Collection\" CollectionType=\"Spatial\">");
        xml.line(4, "<Time Value=\"" + format_double(step.time_s) + "\"/>");
        for (const auto& [name, value] : step.information)
            xml.line(4,
                     "<Information Name=\"" + escape_xml(name) + "\" Value=\"" + escape_xml(value) + "\"/>");
        for (const auto& g : step.grids) grid(xml, 4, series.h5_file_name, g);
        xml.line(3, "</Grid>");
    }
    xml.line(2, "</Grid>");
    xml.line(1, "</Domain>");
    xml.line(0, "</Xdmf>");
    return xml.take();
}

void write_xdmf_file(const std::filesystem::path& xdmf_path, const XdmfSeries& series) {
    const std::string text = xdmf_document(series);
    std::filesystem::path tmp = xdmf_path;
    tmp += ".tmp";
    std::error_code ec;
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error("XDMF: cannot create '" + tmp.string() + "'");
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        out.close();
        if (!out) {
            std::filesystem::remove(tmp, ec);  // a full disk leaves no partial sidecar behind
            throw std::runtime_error("XDMF: cannot write '" + tmp.string() + "'");
        }
    }
    std::filesystem::rename(tmp, xdmf_path, ec);
    if (ec) {
        const std::string why = ec.message();
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error("XDMF: cannot rename '" + tmp.string() + "' to '" + xdmf_path.string() +
                                 "': " + why);
    }
}

}  // namespace gmdem::io
