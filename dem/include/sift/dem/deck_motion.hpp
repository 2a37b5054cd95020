#pragma once
// Rigid sinusoidal motion of the deck: s(t) = A sin(2 pi f t) e, with e in the Y-Z plane at angle beta
// to the deck surface (beta = 90 deg: normal to the deck). Contacts use the deck velocity ds/dt.
#include <cmath>
#include <numbers>

#include "sift/core/vec3.hpp"

namespace sift::dem {

using core::Vec3;

struct DeckMotion {
  double amplitude = 0;  // m
  double frequency_hz = 0;
  double angle_rad = std::numbers::pi / 2;

  Vec3 direction() const { return {0.0, std::cos(angle_rad), std::sin(angle_rad)}; }
  double omega() const { return 2.0 * std::numbers::pi * frequency_hz; }
  Vec3 displacement(double t) const { return amplitude * std::sin(omega() * t) * direction(); }
  Vec3 velocity(double t) const { return amplitude * omega() * std::cos(omega() * t) * direction(); }
  double period() const { return frequency_hz > 0 ? 1.0 / frequency_hz : 0.0; }
};

}  // namespace sift::dem
