#pragma once
// Lanes along the flow and a hazard that falls with the attempt number (docs/models.md, "Lanes along the
// flow"). Slots across the flow leave solid bars b_x wide between the slot columns; a sphere whose centre
// lies over such a bar meets no hole however far it travels along the deck, until lateral mixing moves it
// over an aperture column (docs/study-aperture-shape.md: across-flow decks lose fines).
//
// Two lane states per particle: A, its centre in a passable band (the a_x - d of each pitch p_x where a
// sphere of diameter d fits between the long rims), and B, the blocked band (b_x + d wide). All passage
// happens in A: the deck-averaged hazard per metre H = lambda q (q = -ln(1 - p) per attempt) is carried
// by A alone, H / f_A. Lateral mixing, a diffusion of diffusivity D per metre travelled (the variance of the
// position across the flow grows by 2 D per metre), moves particles out of B at kappa_B = 12 D / w_B^2 (the
// inverse mean exit distance of a walker placed uniformly in a band of width w_B) and out of A at kappa_A =
// kappa_B f_B / f_A (no passage: the occupancy stays uniform). Fast mixing (D -> infinity) or no blocked band
// (w_B -> 0) gives back exp(-H y) = (1 - p)^(lambda y).
//
// Heterogeneous activity (frailty): each particle's clock runs at a rate a ~ Gamma(mean 1, variance c)
// (spheres riding high in the bed attempt less often, docs/study-aperture-shape.md: the life tables'
// falling hazard), which turns each exp(mu y) into (1 - c mu y)^(-1/c); c = 0 is the homogeneous case.
#include "sift/core/screen_design.hpp"

namespace sift::process_models {

struct LaneGeometry {
  double passable_fraction = 1.0;  // f_A = (a_x - d) / p_x, 0 when the sphere does not fit across
  double blocked_width = 0.0;      // w_B = b_x + d, m
};

/// The lanes a sphere of diameter d sees on a deck: the passable and blocked bands across the flow.
LaneGeometry lane_geometry(const core::ScreenDesign& s, double d);

/// Fraction still on the deck after travelling y (m) with deck-averaged hazard `hazard_per_m` (H, 1/m)
/// concentrated in the passable band, lateral diffusivity `diffusivity` (D, m^2 per m travelled) and
/// frailty variance `frailty` (c >= 0). In [0, 1], nonincreasing in y and in H.
double lane_survival(double hazard_per_m, const LaneGeometry& lanes, double diffusivity, double frailty,
                     double y);

/// The same without lanes (well mixed across the deck): (1 + c H y)^(-1/c), exp(-H y) at c = 0.
double frailty_survival(double hazard_per_m, double frailty, double y);

}  // namespace sift::process_models
