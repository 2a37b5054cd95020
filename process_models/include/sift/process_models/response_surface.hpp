#pragma once
// An empirical screen model in the operating variables (docs/models.md, "A response surface in the
// operating variables"): the complementary log-log of each class's passing is linear in the variables a
// designer sets, the response-surface form of experimental design (Box & Wilson 1951) laid on the
// Whiten & White structure with a gamma frailty. It has no mechanism: it says what the DEM designs it
// was fitted to say, within their domain, and the fit's domain check says where that ends.
//
// Class i (diameter d_i) of a deck with apertures a_x x a_y and open area OA has a hazard per metre of
// deck travelled
//   ln h_i = ln n_0 + e ln OA + k_i ln f_i + o ln r + (g + g_q x_q)(d_i / d_bar - 1) + b . x,
//   f_i = (1 - d_i / a_x)(1 - d_i / a_y),  k_i = k_0 + k_G x_G + k_alpha x_alpha + k_q x_q  (>= 0),
//   o = o_along + o_along,G x_G on slots along the flow (a_y > a_x), o_across + o_across,G x_G on slots
//   across it, r = max(a_x, a_y) / min(a_x, a_y),
// with the operating variables taken from a reference screen (the middle of the operating-space study):
//   x_G = ln(Gamma_n / 2), Gamma_n = A omega^2 sin(beta) / (g cos(alpha)) the normal throw number,
//   x_alpha = tan(alpha) - tan(15 deg) the incline,
//   x_f = ln(frequency / 20 Hz) the frequency at a fixed throw number,
//   x_q = ln(q / 2.31 kg/s/m) the feed rate per metre of width,
//   x_beta = beta - 45 deg (rad) the stroke angle to the deck,
// and d_bar the feed's mass-weighted mean diameter (the coarse ride on the bed's mean: Standish 1985).
// A class passes 1 - (1 + c h_i y)^(-1/c) after travelling y (c = 0: 1 - e^(-h_i y)); a class with
// f_i = 0 passes nothing.
#include <span>
#include <string>
#include <vector>

#include "sift/core/feed.hpp"
#include "sift/core/passing_result.hpp"
#include "sift/core/screen_design.hpp"
#include "sift/process_models/parameter.hpp"

namespace sift::process_models {

/// The operating variables of the response surface, each measured from its reference (see above).
struct OperatingDeviation {
  double log_throw = 0;      // x_G
  double tan_incline = 0;    // x_alpha
  double log_frequency = 0;  // x_f
  double log_feed = 0;       // x_q
  double stroke_rad = 0;     // x_beta
};
/// Throws core::InputError naming the field for a deck that does not vibrate (Gamma_n <= 0) or a feed
/// rate or width that is not positive: the surface's variables are logarithms of them.
OperatingDeviation operating_deviation(const core::ScreenDesign& design, const core::Feed& feed);

struct ResponseSurface {
  /// The parameters' positions in a parameter vector (`sift fit --list-models` gives their names).
  enum Parameter : std::size_t {
    kRate,
    kOpenArea,
    kExponent,
    kExponentThrow,
    kExponentIncline,
    kExponentFeed,
    kAlong,
    kAlongThrow,
    kAcross,
    kAcrossThrow,
    kSize,
    kSizeFeed,
    kThrow,
    kIncline,
    kFrequency,
    kFeed,
    kStroke,
    kFrailty,
    kParameterCount,
  };
  static std::string name() { return "response-surface"; }
  static std::vector<ParameterDescriptor> parameters();
  /// h_i, per metre of deck travelled (1/m), for every feed class.
  static std::vector<double> hazard_per_m(const core::ScreenDesign& design, const core::Feed& feed,
                                          std::span<const double> params);
  static core::PassingResult predict(const core::ScreenDesign& design, const core::Feed& feed,
                                     std::span<const double> params, int segments);
};

}  // namespace sift::process_models
