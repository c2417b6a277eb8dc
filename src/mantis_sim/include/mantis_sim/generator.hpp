// Procedural office worlds: a corridor with offices on both sides, closed doors,
// desks with clutter (mugs, paper cups, staplers and distractors, partial
// occlusion, objects at desk edges), posters of mugs/cups on the walls, lights,
// and annotations (door approach poses, desk scan poses). Deterministic: the
// same parameters give the same world (and the same YAML bytes).
#pragma once

#include <cstdint>

#include "mantis_sim/world.hpp"

namespace mantis_sim
{

struct GeneratorParams
{
  uint32_t seed = 1;
  int offices = 4;       ///< 1..32; offices alternate north/south of the corridor
  int mugs = -1;         ///< total mugs; -1 = round(25 * offices / 4)
  int paper_cups = -1;   ///< total paper cups; -1 = round(10 * offices / 4)
  int staplers = -1;     ///< total staplers; -1 = round(1.5 * offices)
  int distractors_per_desk = 4;  ///< cans, glasses, bottles, books, boxes, tape dispensers, phones
  double office_width = 4.0;     ///< along the corridor [m]
  double office_depth = 4.0;     ///< away from the corridor [m]
  double corridor_width = 2.0;   ///< [m]
  double latched_fraction = 0.5; ///< share of doors that are latched (the rest swing when pushed)
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Generate a world. Throws std::runtime_error when the requested objects do not
/// fit on the desks (try another seed or fewer objects).
World generate_world(const GeneratorParams& params);

}  // namespace mantis_sim
