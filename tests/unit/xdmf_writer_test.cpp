// The XDMF sidecar: well-formed XML, and every HDF reference it makes exists in the .h5 with the shape and
// element type the XML claims (what ParaView's Xdmf3 reader relies on).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/result_file.hpp"
#include "engine/io/xdmf_writer.hpp"

namespace fs = std::filesystem;
using namespace gmdem::io;

namespace {

fs::path temp_dir() {
    const fs::path d = fs::path(GMDEM_BINARY_DIR) / "test-tmp" /
                       ("xdmf_writer_" + std::to_string(::getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// ----------------------------------------------------------------------------- a tiny strict XML reader
// Enough XML for this check: prolog, elements, attributes in double or single quotes, text, the five
// predefined entities and numeric character references. Throws on anything not well formed.
struct Element {
    std::string name;
    std::map<std::string, std::string> attrs;
    std::string text;
    std::vector<std::unique_ptr<Element>> children;

    std::vector<const Element*> all(const std::string& n) const {
        std::vector<const Element*> out;
        for (const auto& c : children)
            if (c->name == n) out.push_back(c.get());
        return out;
    }
    const Element& one(const std::string& n) const {
        const auto v = all(n);
        if (v.size() != 1) throw std::runtime_error("expected one <" + n + "> in <" + name + ">");
        return *v[0];
    }
    const std::string& attr(const std::string& n) const {
        const auto it = attrs.find(n);
        if (it == attrs.end()) throw std::runtime_error("<" + name + "> lacks attribute " + n);
        return it->second;
    }
};

class XmlReader {
  public:
    explicit XmlReader(std::string text) : s_(std::move(text)) {}

    std::unique_ptr<Element> parse() {
        skip_ws();
        if (s_.compare(i_, 5, "<?xml") == 0) {
            const auto end = s_.find("?>", i_);
            if (end == std::string::npos) throw std::runtime_error("unterminated XML declaration");
            i_ = end + 2;
        }
        skip_misc();
        auto root = element();
        skip_misc();
        if (i_ != s_.size()) throw std::runtime_error("content after the root element");
        return root;
    }

  private:
    static bool name_char(char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
    }
    void skip_ws() {
        while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    void skip_misc() {
        while (true) {
            skip_ws();
            if (s_.compare(i_, 4, "<!--") == 0) {
                const auto end = s_.find("-->", i_);
                if (end == std::string::npos) throw std::runtime_error("unterminated comment");
                i_ = end + 3;
            } else {
                return;
            }
        }
    }
    std::string name() {
        const std::size_t start = i_;
        while (i_ < s_.size() && name_char(s_[i_])) ++i_;
        if (i_ == start || std::isdigit(static_cast<unsigned char>(s_[start])))
            throw std::runtime_error("bad name at offset " + std::to_string(start));
        return s_.substr(start, i_ - start);
    }
    void expect(char c) {
        if (i_ >= s_.size() || s_[i_] != c)
            throw std::runtime_error(std::string("expected '") + c + "' at offset " + std::to_string(i_));
        ++i_;
    }
    std::string decode(const std::string& raw) {
        std::string out;
        for (std::size_t k = 0; k < raw.size(); ++k) {
            if (raw[k] == '<') throw std::runtime_error("raw '<' in text or attribute");
            if (raw[k] != '&') {
                out += raw[k];
                continue;
            }
            const auto semi = raw.find(';', k);
            if (semi == std::string::npos) throw std::runtime_error("unterminated entity");
            const std::string ent = raw.substr(k + 1, semi - k - 1);
            if (ent == "amp")
                out += '&';
            else if (ent == "lt")
                out += '<';
            else if (ent == "gt")
                out += '>';
            else if (ent == "quot")
                out += '"';
            else if (ent == "apos")
                out += '\'';
            else if (ent.size() > 1 && ent[0] == '#')
                out += static_cast<char>(std::stoi(ent.substr(1)));
            else
                throw std::runtime_error("unknown entity &" + ent + ";");
            k = semi;
        }
        return out;
    }
    std::unique_ptr<Element> element() {
        expect('<');
        auto e = std::make_unique<Element>();
        e->name = name();
        while (true) {
            skip_ws();
            if (i_ >= s_.size()) throw std::runtime_error("unterminated tag <" + e->name);
            if (s_[i_] == '/') {
                ++i_;
                expect('>');
                return e;
            }
            if (s_[i_] == '>') {
                ++i_;
                break;
            }
            const std::string an = name();
            skip_ws();
            expect('=');
            skip_ws();
            const char q = s_[i_];
            if (q != '"' && q != '\'') throw std::runtime_error("unquoted attribute " + an);
            ++i_;
            const auto end = s_.find(q, i_);
            if (end == std::string::npos) throw std::runtime_error("unterminated attribute " + an);
            if (!e->attrs.emplace(an, decode(s_.substr(i_, end - i_))).second)
                throw std::runtime_error("duplicate attribute " + an + " on <" + e->name + ">");
            i_ = end + 1;
        }
        while (true) {
            const auto lt = s_.find('<', i_);
            if (lt == std::string::npos) throw std::runtime_error("unclosed <" + e->name + ">");
            e->text += decode(s_.substr(i_, lt - i_));
            i_ = lt;
            if (s_.compare(i_, 4, "<!--") == 0) {
                skip_misc();
                continue;
            }
            if (s_.compare(i_, 2, "</") == 0) {
                i_ += 2;
                const std::string closing = name();
                if (closing != e->name)
                    throw std::runtime_error("</" + closing + "> closes <" + e->name + ">");
                skip_ws();
                expect('>');
                return e;
            }
            e->children.push_back(element());
        }
    }

    std::string s_;
    std::size_t i_ = 0;
};

std::string trim(std::string s) {
    const auto a = s.find_first_not_of(" \t\r\n");
    const auto b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::uint64_t> parse_dims(const std::string& text) {
    std::istringstream in(text);
    std::vector<std::uint64_t> out;
    std::uint64_t v = 0;
    while (in >> v) out.push_back(v);
    return out;
}

// What the XML claims about one DataItem, checked against the HDF5 file with the raw C API.
// Returns the dataset's dims.
std::vector<std::uint64_t> check_data_item(const Element& item, const fs::path& xdmf_dir) {
    EXPECT_EQ(item.attr("Format"), "HDF");
    const std::string ref = trim(item.text);
    const auto colon = ref.find(':');
    EXPECT_NE(colon, std::string::npos) << ref;
    const std::string file = ref.substr(0, colon), path = ref.substr(colon + 1);
    EXPECT_FALSE(fs::path(file).is_absolute()) << "HDF references must be relative: " << ref;
    EXPECT_EQ(path.front(), '/') << ref;
    const fs::path h5 = xdmf_dir / file;
    const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    EXPECT_GE(f, 0) << "cannot open " << h5;
    if (f < 0) return {};
    std::vector<std::uint64_t> dims;
    // Every component of the path must exist (H5Lexists needs its parents to exist).
    std::string prefix;
    bool ok = true;
    for (std::size_t k = 1; k <= path.size() && ok; ++k) {
        if (k == path.size() || path[k] == '/') {
            prefix = path.substr(0, k);
            ok = H5Lexists(f, prefix.c_str(), H5P_DEFAULT) > 0;
            EXPECT_TRUE(ok) << "missing in the .h5: " << prefix << " (from " << ref << ")";
        }
    }
    if (ok) {
        const hid_t obj = H5Oopen(f, path.c_str(), H5P_DEFAULT);
        EXPECT_GE(obj, 0) << path;
        EXPECT_EQ(H5Iget_type(obj), H5I_DATASET) << path;
        H5Oclose(obj);
        const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
        const hid_t s = H5Dget_space(d);
        std::vector<hsize_t> hd(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
        H5Sget_simple_extent_dims(s, hd.data(), nullptr);
        dims.assign(hd.begin(), hd.end());
        EXPECT_EQ(parse_dims(item.attr("Dimensions")), dims) << "Dimensions of " << ref;
        // NumberType / Precision must describe the stored type.
        const hid_t t = H5Dget_type(d);
        const H5T_class_t cls = H5Tget_class(t);
        const std::size_t size = H5Tget_size(t);
        const bool is_signed = cls == H5T_INTEGER && H5Tget_sign(t) == H5T_SGN_2;
        std::string expected;
        if (cls == H5T_FLOAT)
            expected = "Float";
        else if (cls == H5T_INTEGER && size == 1)
            expected = is_signed ? "Char" : "UChar";
        else if (cls == H5T_INTEGER)
            expected = is_signed ? "Int" : "UInt";
        EXPECT_EQ(item.attr("NumberType"), expected) << ref;
        EXPECT_EQ(item.attr("Precision"), std::to_string(size)) << ref;
        H5Tclose(t);
        H5Sclose(s);
        H5Dclose(d);
    }
    H5Fclose(f);
    return dims;
}

Snapshot sheet(std::size_t n, double t) {
    Snapshot s;
    s.time_s = t;
    s.strain = t * 10;
    s.displacement_m = t * 1e-2;
    for (std::size_t i = 0; i < n; ++i) {
        s.x.push_back(static_cast<double>(i) * 3e-4);
        s.y.push_back(0);
        s.z.push_back(0);
        s.ux.push_back(t * 1e-3);
        s.uy.push_back(0);
        s.uz.push_back(0);
        s.radius.push_back(1.5e-4);
        s.tag.push_back(i == 0 ? 1 : 0);
        if (i + 1 < n) {
            s.bond_i.push_back(static_cast<std::uint32_t>(i));
            s.bond_j.push_back(static_cast<std::uint32_t>(i + 1));
            s.bond_normal_force_N.push_back(static_cast<float>(i) * 0.5f);
            s.bond_shear_force_N.push_back(0.1f);
            s.bond_broken.push_back(i == 2 ? 1 : 0);
        }
    }
    s.label = "t=" + std::to_string(t) + " <&\"'>";  // characters that need escaping
    return s;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

TEST(XdmfWriter, NumberTypesFollowTheXdmfRules) {
    EXPECT_STREQ(xdmf_number_type(H5Type::f64).first, "Float");
    EXPECT_EQ(xdmf_number_type(H5Type::f64).second, 8);
    EXPECT_STREQ(xdmf_number_type(H5Type::f32).first, "Float");
    EXPECT_EQ(xdmf_number_type(H5Type::f32).second, 4);
    EXPECT_STREQ(xdmf_number_type(H5Type::i32).first, "Int");
    EXPECT_STREQ(xdmf_number_type(H5Type::u32).first, "UInt");
    EXPECT_EQ(xdmf_number_type(H5Type::u32).second, 4);
    EXPECT_STREQ(xdmf_number_type(H5Type::u8).first, "UChar");
    EXPECT_EQ(xdmf_number_type(H5Type::u8).second, 1);
    EXPECT_THROW(xdmf_number_type(H5Type::other), std::invalid_argument);
}

TEST(XdmfWriter, RejectsMalformedDescriptions) {
    XdmfSeries series;
    series.h5_file_name = "r.h5";
    XdmfStep step;
    XdmfGrid g;
    g.name = "p";
    g.connectivity = {"/ids", {4}, H5Type::u32};
    g.geometry_xyz = {"/pos", {4, 2}, H5Type::f64};  // not 3 columns
    step.grids.push_back(g);
    series.steps.push_back(step);
    EXPECT_THROW(xdmf_document(series), std::invalid_argument);
    series.steps[0].grids[0].geometry_xyz.dims = {4, 3};
    series.steps[0].grids[0].attributes.push_back(
        {"r", XdmfCenter::node, XdmfValueKind::scalar, {"/r", {5}, H5Type::f64}});
    EXPECT_THROW(xdmf_document(series), std::invalid_argument);  // 5 values for 4 points
    series.steps[0].grids[0].attributes.clear();
    EXPECT_NO_THROW(XmlReader(xdmf_document(series)).parse());
}

TEST(XdmfWriter, ResultSidecarIsWellFormedAndEveryReferenceExists) {
    const fs::path dir = temp_dir();
    {
        ResultFileWriter w(dir / "result.h5");
        w.write_curve({{"time_s", "force_N"}, {{0, 0}, {1, 2}}});
        w.add_snapshot(sheet(6, 0.0));
        w.add_snapshot(sheet(6, 0.25));
        w.add_snapshot(sheet(1, 0.5));  // one particle, no bonds: no bonds grid
        w.close();
    }
    const fs::path xdmf = dir / "result.xdmf";
    ASSERT_TRUE(fs::exists(xdmf));
    const std::string text = read_text(xdmf);
    std::unique_ptr<Element> root;
    ASSERT_NO_THROW(root = XmlReader(text).parse()) << text;

    EXPECT_EQ(root->name, "Xdmf");
    EXPECT_EQ(root->attr("Version"), "3.0");
    const Element& temporal = root->one("Domain").one("Grid");
    EXPECT_EQ(temporal.attr("GridType"), "Collection");
    EXPECT_EQ(temporal.attr("CollectionType"), "Temporal");
    const auto steps = temporal.all("Grid");
    ASSERT_EQ(steps.size(), 3u);

    const std::vector<double> times = {0.0, 0.25, 0.5};
    std::size_t data_items = 0;
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const Element& step = *steps[k];
        EXPECT_EQ(step.attr("GridType"), "Collection");
        EXPECT_EQ(step.attr("CollectionType"), "Spatial");
        EXPECT_DOUBLE_EQ(std::stod(step.one("Time").attr("Value")), times[k]);
        bool saw_label = false;
        for (const Element* info : step.all("Information"))
            if (info->attr("Name") == "label") {
                saw_label = true;
                EXPECT_NE(info->attr("Value").find("<&\"'>"), std::string::npos);  // escaped, then decoded
            }
        EXPECT_TRUE(saw_label);

        const auto grids = step.all("Grid");
        ASSERT_EQ(grids.size(), k < 2 ? 2u : 1u);
        for (const Element* g : grids) {
            EXPECT_EQ(g->attr("GridType"), "Uniform");
            const Element& topo = g->one("Topology");
            const Element& geom = g->one("Geometry");
            EXPECT_EQ(geom.attr("GeometryType"), "XYZ");
            const auto topo_dims = check_data_item(topo.one("DataItem"), dir);
            const auto geom_dims = check_data_item(geom.one("DataItem"), dir);
            data_items += 2;
            ASSERT_EQ(geom_dims.size(), 2u);
            EXPECT_EQ(geom_dims[1], 3u);
            ASSERT_FALSE(topo_dims.empty());
            EXPECT_EQ(std::stoull(topo.attr("NumberOfElements")), topo_dims[0]);
            const std::string& name = g->attr("Name");
            std::map<std::string, const Element*> attrs;
            for (const Element* a : g->all("Attribute")) attrs[a->attr("Name")] = a;
            if (name == "particles") {
                EXPECT_EQ(topo.attr("TopologyType"), "Polyvertex");
                EXPECT_EQ(topo.attr("NodesPerElement"), "1");
                EXPECT_EQ(topo_dims[0], geom_dims[0]);
                ASSERT_EQ(attrs.size(), 3u);
                EXPECT_EQ(attrs.at("radius")->attr("AttributeType"), "Scalar");
                EXPECT_EQ(attrs.at("displacement")->attr("AttributeType"), "Vector");
                EXPECT_EQ(attrs.at("tag")->attr("AttributeType"), "Scalar");
            } else {
                EXPECT_EQ(name, "bonds");
                EXPECT_EQ(topo.attr("TopologyType"), "Polyline");
                EXPECT_EQ(topo.attr("NodesPerElement"), "2");
                EXPECT_EQ(topo_dims, (std::vector<std::uint64_t>{5, 2}));
                ASSERT_EQ(attrs.size(), 3u);
                EXPECT_TRUE(attrs.count("bond_normal_force_N"));
                EXPECT_TRUE(attrs.count("bond_shear_force_N"));
                EXPECT_TRUE(attrs.count("bond_broken"));
            }
            for (const auto& [aname, a] : attrs) {
                const auto dims = check_data_item(a->one("DataItem"), dir);
                ++data_items;
                ASSERT_FALSE(dims.empty()) << aname;
                const std::string& center = a->attr("Center");
                if (center == "Node") {
                    EXPECT_EQ(dims[0], geom_dims[0]) << aname;
                } else if (center == "Cell") {
                    EXPECT_EQ(dims[0], topo_dims[0]) << aname;
                } else {
                    ADD_FAILURE() << aname << " has Center=" << center;
                }
                if (a->attr("AttributeType") == "Vector") {
                    EXPECT_EQ(dims, (std::vector<std::uint64_t>{dims[0], 3}));
                }
            }
        }
    }
    EXPECT_EQ(data_items, 2u * (5 + 5) + 5u);  // 5 per grid: topology, geometry, 3 attributes
    EXPECT_TRUE(check_result_file(dir / "result.h5").empty());
}

TEST(XdmfWriter, FolderCanBeMoved) {
    const fs::path dir = temp_dir();
    fs::create_directories(dir / "job_a");
    {
        ResultFileWriter w(dir / "job_a" / "result.h5");
        w.add_snapshot(sheet(4, 1.0));
    }
    fs::rename(dir / "job_a", dir / "moved");
    const auto root = XmlReader(read_text(dir / "moved" / "result.xdmf")).parse();
    std::vector<const Element*> items;
    const auto collect = [&items](const Element& e, const auto& self) -> void {
        if (e.name == "DataItem") items.push_back(&e);
        for (const auto& c : e.children) self(*c, self);
    };
    collect(*root, collect);
    EXPECT_EQ(items.size(), 10u);
    for (const Element* item : items)
        EXPECT_FALSE(check_data_item(*item, dir / "moved").empty()) << item->text;
}

// Where ParaView is installed (scripts/install-deps --with-paraview; make figures runs this test), open the
// sidecar with the readers ParaView offers and check what they build: the particles as poly-vertex points
// with radius (double), displacement (3 components) and tag (unsigned char); the bonds as 2-node lines with
// cell data bond_normal_force_N (float), bond_shear_force_N, bond_broken (unsigned char). Debian 12 ships
// pvbatch but no pvpython; either runs the script, and neither needs a display to read data.
TEST(XdmfWriter, ParaViewReadersOpenTheSidecar) {
    std::string paraview;
    if (std::system("command -v pvpython >/dev/null 2>&1") == 0)
        paraview = "pvpython --force-offscreen-rendering";
    else if (std::system("command -v pvbatch >/dev/null 2>&1") == 0)
        paraview = "pvbatch";
    else
        GTEST_SKIP() << "neither pvpython nor pvbatch is installed (scripts/install-deps --with-paraview)";
    const fs::path dir = temp_dir();
    {
        ResultFileWriter w(dir / "result.h5");
        w.add_snapshot(sheet(6, 0.0));
        w.add_snapshot(sheet(6, 0.25));
    }
    const fs::path script = dir / "check.py";
    std::ofstream(script) << R"PY(
import sys
from paraview import simple, servermanager as sm
fn = sys.argv[1]
ok = True
def fail(msg):
    global ok
    ok = False
    print("FAIL", msg)
for reader in ("Xdmf3ReaderS", "Xdmf3ReaderT", "XDMFReader"):
    ctor = getattr(simple, reader)
    r = ctor(FileNames=[fn]) if reader == "XDMFReader" else ctor(FileName=[fn])
    r.UpdatePipelineInformation()
    if list(r.TimestepValues) != [0.0, 0.25]:
        fail("%s timesteps %s" % (reader, list(r.TimestepValues)))
    r.UpdatePipeline(0.25)
    d = sm.Fetch(r)
    it = d.NewIterator()
    it.InitTraversal()
    seen = []
    while not it.IsDoneWithTraversal():
        b = it.GetCurrentDataObject()
        pd, cd = b.GetPointData(), b.GetCellData()
        if cd.GetArray("bond_normal_force_N") is not None:
            seen.append("bonds")
            if b.GetNumberOfCells() != 5 or b.GetNumberOfPoints() != 6: fail("%s bonds %d cells" % (reader, b.GetNumberOfCells()))
            if any(b.GetCell(i).GetNumberOfPoints() != 2 for i in range(5)): fail(reader + " bond cells are not 2-node lines")
            if cd.GetArray("bond_normal_force_N").GetDataTypeAsString() != "float": fail(reader + " force type")
            if cd.GetArray("bond_normal_force_N").GetRange(0) != (0.0, 2.0): fail(reader + " force range")
            if cd.GetArray("bond_broken").GetDataTypeAsString() != "unsigned char": fail(reader + " broken type")
            if cd.GetArray("bond_shear_force_N") is None: fail(reader + " no shear force")
        elif pd.GetArray("radius") is not None:
            seen.append("particles")
            if b.GetNumberOfPoints() != 6: fail("%s particles %d points" % (reader, b.GetNumberOfPoints()))
            if pd.GetArray("displacement").GetNumberOfComponents() != 3: fail(reader + " displacement")
            if pd.GetArray("tag").GetDataTypeAsString() != "unsigned char": fail(reader + " tag type")
            if abs(b.GetPoint(5)[0] - 5 * 3e-4) > 1e-12: fail(reader + " positions")
        it.GoToNextItem()
    if sorted(seen) != ["bonds", "particles"]: fail("%s blocks %s" % (reader, seen))
    simple.Delete(r)
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)
)PY";
    const fs::path log = dir / "paraview.log";
    const std::string cmd = "timeout 300 " + paraview + " '" + script.string() + "' '" +
                            (dir / "result.xdmf").string() + "' > '" + log.string() + "' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << read_text(log);
}
