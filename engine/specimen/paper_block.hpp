#pragma once
// "paper-block-d6693": the tensile geometry that reproduces the sphere counts Meidani, Meguid & Chouinard
// report (section 2.2.1: 28,564 spheres of 0.3 mm for 1 layer, 171,384 = 6 x 28,564 for 6 layers).
//
// What the counts say (worked out for gmdem; see also the final report of the specimen work):
// - The D638 Type IV dumbbell cannot hold them: the full 115 mm dumbbell has an area of 1504 mm^2, i.e.
//   ~19,300 centres of a 0.3 mm hexagonal lattice (cell sqrt(3)/2 d^2 = 0.07794 mm^2); clipped to the
//   modelled 64 + 2 x 2.5 mm it holds ~8,100. 28,564 cells are 2226 mm^2: more than the 115 x 19 mm box
//   (2185 mm^2) of the whole dumbbell.
// - 28,564 = 2^2 x 37 x 193. An exhaustive search of m rows alternating n and n' (|n - n'| <= 1) sites
//   gives, besides degenerate strips: 37 x 772, 74 x 386, 137 x 208/209, 139 x 205/206, 148 x 193,
//   296 x 96/97, 386 x 74, 411 x 69/70, 417 x 68/69. Only 74 x 386 fits the 115 x 19 mm specimen with rows
//   along the pulling axis (across it, 386 x 74 and 411 x 69/70 span 100 x 21.9 and 106.5 x 20.7 mm). 74 rows
//   of pitch d sqrt(3)/2 = 0.2598 mm span 18.97 mm between centres: the 19 mm overall width WO. 386 columns
//   of pitch 0.3 mm span 115.5 mm: about the 115 mm overall length LO. So the paper's sheet is the lattice
//   YADE's pack.regularHexa lays over a ~115.5 x 19 mm box with every site kept: regularHexa takes int(dim/a)
//   + 1 sites per row and int(dim_y/(a sqrt(3)/2)) + 1 rows from the predicate's bounding box; for 115 x 19
//   exactly that is 384 x 74 = 28,416 (0.5 % short), 386 needs a length in [115.5, 115.8) mm (or a slightly
//   negative gap, a = 2r + gap in (0.2965, 0.2987] mm, with the 115 x 19 box). A scan of boxes on a 0.1 mm
//   grid with regularHexa's lattice phase (first site at the box corner + r) finds 28,564 exactly only for:
//   every site kept, 115.5-115.7 x 19.0-19.2 mm; centre inside, 115.9 x 19.2-19.3 mm; sphere inside (what
//   regularHexa's own predicate(pt, radius) call with pack.inAlignedBox does), 116.0-116.1 x 19.3-19.5 mm.
//   The 115 x 19 mm box itself gives 28,416 / 27,959 / 27,540 under those three conventions.
//   Exact 6 x 28,564 for 6 layers also points at a full rectangular block (every layer holds the whole
//   row x column array), not at a clipped outline, whose layers would differ by a few boundary spheres.
// - How sure: the 74 x 386 array is certain to be the count's structure only in the sense that it is the
//   one factorisation matching 19 mm; the exact box they used is not recoverable from the paper, and the
//   paper's text (W = 6 mm, "narrow section" in Fig. 8) describes a dumbbell, so the paper's counts and its
//   description disagree. This variant reproduces the counts; astm-d6693-iv reproduces the description.
//
// The outline here: a rectangle of 386 d_ref x 74 d_ref sqrt(3)/2 = 115.8 x 19.2258 mm (d_ref = 0.3 mm;
// times `scale`), i.e. the 386 x 74 hexagonal cells, centred at the origin, with the lattice phased so the
// outermost centres lie d/4 (along rows) and h/2 (across rows) inside the edges. With d = 0.3 mm at
// lattice_angle 0 every row of every layer (A and B of the HCP stacking alike) holds exactly 386 spheres
// and every layer 74 rows: 28,564 per layer, exactly 171,384 for 6 layers.
// Tags, by analogy with the Type IV: the block is the whole 115 mm specimen, so the grips are everything
// beyond the D6693 grip separation (|x| > 32 mm, about 25.9 mm of grip at each end: the paper's count
// includes the full grips, so grip_length_modeled_mm is not applied); gauge marks at x = +-16.5 mm (33 mm);
// narrow_width = the block's real width, 19.2258 mm: the block is a rectangle, so force per width is force
// over the width the force actually runs through (dividing by 6 mm would treat it as a dumbbell it isn't).
#include "engine/specimen/hex_lattice.hpp"

namespace gmdem::specimen::paper_block {

inline constexpr int kColumns = 386;                 // spheres per row (along x)
inline constexpr int kRows = 74;                     // rows (across the width)
inline constexpr double kReferenceDiameterMm = 0.3;  // the paper's sphere diameter

// Block sides before scaling [mm]: 386 x 0.3 = 115.8 and 74 x 0.3 sqrt(3)/2 = 19.2258.
double length_mm();
double width_mm();

// Lattice origin (layer-0 site (0, 0)) for a block of the given scaled sides: a row d/4 inside the left
// edge, the first row h/2 above the bottom edge (h = d sqrt(3)/2).
LatticeSpec lattice_for(double length_m, double width_m, double sphere_diameter_m, double lattice_angle_rad,
                        int layers);

}  // namespace gmdem::specimen::paper_block
