// build_specimen: dispatch on the shape, lattice fill, tags, gauge marks and nominal geometry.
#include "engine/specimen/build.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/specimen/hex_lattice.hpp"
#include "engine/specimen/outline_d6693.hpp"
#include "engine/specimen/outline_disc.hpp"
#include "engine/specimen/outline_rectangle.hpp"
#include "engine/specimen/paper_block.hpp"
#include "engine/specimen/specimen_input.hpp"
#include "engine/specimen/tags.hpp"

namespace gmdem::specimen {

namespace {

constexpr double kMm = 1e-3;

// Lengths of a tensile specimen after scaling [m].
struct TensileLayout {
    double half_length_m = 0;      // modelled specimen: x in [-half_length, +half_length]
    double grip_inner_half_m = 0;  // grips are |x| > this
    double mark_x_m = 0;           // gauge marks at x = -mark_x, +mark_x
    double gauge_length_m = 0;
    double narrow_width_m = 0;
};

TensileLayout type_iv_layout(const SpecimenInput& in) {
    const TypeIVDimsMm iv;
    const double k = in.scale * kMm;
    TensileLayout t;
    t.grip_inner_half_m = iv.grip_separation / 2 * k;  // D6693: grips 64 mm apart
    t.half_length_m =
        t.grip_inner_half_m + in.grip_length_modeled_mm * k;  // paper 2.2.1: 2.5 mm of each grip
    t.mark_x_m = iv.gauge_length / 2 * k;                     // D6693: 33 mm gauge length
    t.gauge_length_m = iv.gauge_length * k;
    t.narrow_width_m = iv.narrow_width * k;  // D638 Type IV W = 6 mm
    return t;
}

// Rectangle: length_mm includes a grip zone of grip_length_mm at each end, of which
// min(grip_length_mm, grip_length_modeled_mm) is modelled (as for the Type IV). Grip separation L - 2g.
// gauge_length = the grip separation L - 2g: the protocols take the D6693 strain as grip travel /
// gauge_length, and for a uniform strip that is the mean strain only over the whole free length.
// Gauge marks (the extensometer strain, which uses the marks' own initial distance) at x = +-(L/2 - g)/2,
// the middle half of the free length, away from the grips' end effects.
TensileLayout rectangle_layout(const SpecimenInput& in) {
    const double k = in.scale * kMm;
    TensileLayout t;
    t.grip_inner_half_m = (in.length_mm / 2 - in.grip_length_mm) * k;
    t.half_length_m = t.grip_inner_half_m + std::min(in.grip_length_mm, in.grip_length_modeled_mm) * k;
    t.mark_x_m = t.grip_inner_half_m / 2;
    t.gauge_length_m = 2 * t.grip_inner_half_m;
    t.narrow_width_m = in.width_mm * k;
    return t;
}

// Paper block (paper_block.hpp): the whole 115.8 mm block is kept; grips beyond the D6693 separation.
TensileLayout block_layout(const SpecimenInput& in) {
    const TypeIVDimsMm iv;
    const double k = in.scale * kMm;
    TensileLayout t;
    t.half_length_m = paper_block::length_mm() / 2 * k;
    t.grip_inner_half_m = iv.grip_separation / 2 * k;
    t.mark_x_m = iv.gauge_length / 2 * k;
    t.gauge_length_m = iv.gauge_length * k;
    t.narrow_width_m = paper_block::width_mm() * k;
    return t;
}

LatticeSpec lattice_spec(const SpecimenInput& in) {
    LatticeSpec spec;
    spec.sphere_diameter_m = in.sphere_diameter_mm * kMm;
    spec.lattice_angle_rad = in.lattice_angle_deg * std::numbers::pi / 180.0;
    spec.layers = in.layers;
    return spec;
}

double nominal_thickness_m(const SpecimenInput& in) {
    if (in.nominal_thickness_mm) return *in.nominal_thickness_mm * kMm;
    const double d = in.sphere_diameter_mm * kMm;
    return d + (in.layers - 1) * hcp_layer_spacing_m(d);  // lattice height: bottom to top of the spheres
}

// Thin specimen guard: a lattice too coarse for the outline gives empty grips, marks or clamps.
void require(bool ok, const char* field, const std::string& why) {
    if (!ok) throw std::invalid_argument(std::string("specimen.") + field + ": " + why);
}

void finish_tensile(Specimen& s, const TensileLayout& t) {
    tag_grips(s, t.grip_inner_half_m);
    const auto fixed = std::count(s.tag.begin(), s.tag.end(), Tag::GripFixed);
    const auto moving = std::count(s.tag.begin(), s.tag.end(), Tag::GripMoving);
    require(fixed > 0 && moving > 0, "scale", "too small for sphere_diameter_mm: a grip holds no sphere");
    require(static_cast<std::size_t>(fixed + moving) < s.size(), "scale",
            "too small for sphere_diameter_mm: no free sphere between the grips");
    try {
        set_gauge_marks(s, -t.mark_x_m, t.mark_x_m);
    } catch (const std::invalid_argument&) {
        require(false, "scale", "too small for sphere_diameter_mm: a gauge mark holds no sphere");
    }
    s.gauge_length = t.gauge_length_m;
    s.narrow_width = t.narrow_width_m;
}

double type_iv_area_m2(const TypeIVOutline& outline, double half_length_m) {
    // Midpoint rule on the half width; 512 strips put the estimate within ~0.1 % of the area.
    constexpr int kStrips = 512;
    const double h = 2 * half_length_m / kStrips;
    double area = 0;
    for (int i = 0; i < kStrips; ++i) area += 2 * outline.half_width_m(-half_length_m + (i + 0.5) * h) * h;
    return area;
}

}  // namespace

Specimen build_specimen(const std::string& job_kind, const nlohmann::json& specimen_json) {
    const SpecimenInput in = parse_specimen_input(job_kind, specimen_json);
    const double k = in.scale * kMm;
    Specimen s;
    if (in.shape == "astm-d6693-iv") {
        const TensileLayout t = type_iv_layout(in);
        s = fill_hex_lattice(TypeIVOutline(TypeIVDimsMm{}, in.scale, t.half_length_m), lattice_spec(in));
        require(s.size() > 0, "scale", "too small for sphere_diameter_mm: no sphere in the outline");
        finish_tensile(s, t);
    } else if (in.shape == "rectangle") {
        const TensileLayout t = rectangle_layout(in);
        s = fill_hex_lattice(RectangleOutline(2 * t.half_length_m, t.narrow_width_m), lattice_spec(in));
        require(s.size() > 0, "width_mm", "too narrow for sphere_diameter_mm: no sphere in the outline");
        finish_tensile(s, t);
    } else if (in.shape == "paper-block-d6693") {
        const TensileLayout t = block_layout(in);
        const LatticeSpec base = lattice_spec(in);
        s = fill_hex_lattice(
            RectangleOutline(2 * t.half_length_m, t.narrow_width_m),
            paper_block::lattice_for(2 * t.half_length_m, t.narrow_width_m, base.sphere_diameter_m,
                                     base.lattice_angle_rad, base.layers));
        require(s.size() > 0, "scale", "too small for sphere_diameter_mm: no sphere in the outline");
        finish_tensile(s, t);
    } else {  // astm-d4833-disc (parse_specimen_input admits nothing else for a puncture job)
        s = fill_hex_lattice(DiscOutline(in.diameter_mm / 2 * k), lattice_spec(in));
        require(s.size() > 0, "scale", "too small for sphere_diameter_mm: no sphere in the outline");
        tag_clamped(s, in.opening_diameter_mm / 2 * k);  // D4833 ring opening (45 mm), clamped outside it
        const auto clamped = std::count(s.tag.begin(), s.tag.end(), Tag::Clamped);
        require(clamped > 0, "opening_diameter_mm", "leaves no sphere under the clamp at this sphere size");
        require(static_cast<std::size_t>(clamped) < s.size(), "opening_diameter_mm",
                "leaves no free sphere inside the ring opening at this sphere size");
    }
    s.shape = in.shape;
    s.nominal_thickness = nominal_thickness_m(in);
    return s;
}

std::size_t estimate_particle_count(const std::string& job_kind, const nlohmann::json& specimen_json) {
    const SpecimenInput in = parse_specimen_input(job_kind, specimen_json);
    const double k = in.scale * kMm;
    double area_m2 = 0;
    if (in.shape == "astm-d6693-iv") {
        const TensileLayout t = type_iv_layout(in);
        area_m2 = type_iv_area_m2(TypeIVOutline(TypeIVDimsMm{}, in.scale, t.half_length_m), t.half_length_m);
    } else if (in.shape == "rectangle") {
        const TensileLayout t = rectangle_layout(in);
        area_m2 = 2 * t.half_length_m * t.narrow_width_m;
    } else if (in.shape == "paper-block-d6693") {
        area_m2 = paper_block::length_mm() * paper_block::width_mm() * k * k;
    } else {
        const double r = in.diameter_mm / 2 * k;
        area_m2 = std::numbers::pi * r * r;
    }
    const double per_layer = area_m2 / hex_cell_area_m2(in.sphere_diameter_mm * kMm);
    return static_cast<std::size_t>(std::llround(per_layer * in.layers));
}

}  // namespace gmdem::specimen
