#pragma once
// Self-similarity of a model: rigid motions S of the world that take many of
// its edges onto other edges of it. A camera at S * pose then sees almost
// the same image as at pose, so the tracker and global localization check the
// poses S * estimate before they trust an estimate.
//  - periods: translations (a row of identical cabinets, pillars at a
//    constant spacing);
//  - half-turns about a vertical axis (an aisle with the same cabinets on
//    both sides, seen from either end);
//  - for free motion, half-turns about the model's principal axes through its
//    centre (a box seen from the opposite side).
#include <string>
#include <vector>

#include "core/scene/site_model.h"

namespace ulysse {

struct StructureSymmetry {
  enum class Kind { kTranslation, kHalfTurn };
  Kind kind = Kind::kTranslation;
  Rigid3 world_from_world;  // S: x -> S x (translations: one sign of +-T)
  Vector3 shift = Vector3::Zero();   // kTranslation: T
  Vector3 axis = Vector3::UnitY();   // kHalfTurn: the axis direction...
  Vector3 centre = Vector3::Zero();  // ...and a point on it
  int support = 0;                   // edges that S takes onto an edge
  double fraction = 0;               // support / edges
  std::string Describe() const;      // "shift 0.00 0.00 -3.10 m", "half-turn about y through (0.00, 0.00, -4.65)"
  // The moves that take the structure onto itself: S, and S^-1 for a
  // translation (a half-turn is its own inverse).
  std::vector<Rigid3> Moves() const;
};

struct StructureSymmetryOptions {
  // Planar motion: translations orthogonal to `up` and half-turns about
  // vertical axes; free motion: any translation and half-turns about the
  // principal axes.
  bool planar = true;
  Vector3 up = Vector3::UnitY();
  double min_shift_m = 0.3;          // shorter shifts are the thickness of a panel, not a period
  double max_shift_m = 20;
  double tolerance_m = 0.03;         // endpoints this close coincide
  double min_fraction = 0.3;         // of the edges S must take onto edges, and at least...
  int min_support = 6;
  int max_symmetries = 16;           // strongest first
};

// Symmetries, strongest first (translations T and -T count once); none for a
// model without. O(pairs of edges of the same direction and length).
std::vector<StructureSymmetry> FindStructureSymmetries(const SiteModel& model,
                                                       const StructureSymmetryOptions& options = {});

// How many of the model's edges `world_from_world` takes onto an edge.
int SymmetrySupport(const SiteModel& model, const Rigid3& world_from_world, double tolerance_m);

}  // namespace ulysse
