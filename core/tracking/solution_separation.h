#pragma once
// Solution separation: a pose is only as good as the matches it would keep
// without its doubtful ones. M2 fits it again without the matches a parallel
// line beside could stand for (a stripe's other side, a border's paint), and
// without each of its longest matches in turn (a long line matched to the
// neighbouring edge has no twin, but the pose may rest on it), and, where
// asked, without pairs of the matches that pull it most; a pose that
// moves more than the bound (integrity.max_twin_shift_m / _deg) is not OK.
// The tracker's verdict (Localizer::Step) uses it on frames that would be OK,
// global localization (Relocalizer::Run) on its winner.
#include <limits>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/estimators/line_pose.h"
#include "core/features/segment.h"
#include "core/tracking/m4_refine.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

struct SolutionSeparation {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int twin_matches = 0;  // matches with an unmatched parallel line close beside
  int twin_free_matches = 0;  // the others
  double twin_shift_m = kNaN, twin_shift_deg = kNaN;  // the pose without them (NaN: not fitted)
  double leave_out_shift_m = kNaN, leave_out_shift_deg = kNaN;  // the farthest without one longest match
  double pair_out_shift_m = kNaN, pair_out_shift_deg = kNaN;    // the farthest without a pair of matches

  // Whether a refit lies beyond the bound.
  bool TwinsExceed(const IntegrityOptions& o) const {
    return twin_shift_m > o.max_twin_shift_m || twin_shift_deg > o.max_twin_shift_deg;
  }
  // Some matches are a choice between two lines and too few others are left
  // to fit the pose without them: nothing shows it would stand without them
  // (paint beside most borders: 6 poses 6-7 cm off passed as OK).
  bool TwinsUnchecked(const IntegrityOptions& o) const {
    return twin_matches > 0 && twin_free_matches < o.min_twin_free_matches;
  }
  bool LeaveOutExceeds(const IntegrityOptions& o) const {
    return leave_out_shift_m > o.max_twin_shift_m || leave_out_shift_deg > o.max_twin_shift_deg;
  }
  bool PairOutExceeds(const IntegrityOptions& o) const {
    return pair_out_shift_m > o.max_twin_shift_m || pair_out_shift_deg > o.max_twin_shift_deg;
  }
  bool Exceeds(const IntegrityOptions& o) const {
    return TwinsExceed(o) || TwinsUnchecked(o) || LeaveOutExceeds(o) || PairOutExceeds(o);
  }
};

// Why a pose with TwinsUnchecked is not OK, for a status's reason.
std::string TwinsUncheckedReason(const SolutionSeparation& s, const IntegrityOptions& o);

// The separations of `fit` (a valid M4 outcome on `segments`). The twin refit
// runs when some matches have a twin and at least integrity.min_twin_free_matches
// others remain (fewer: TwinsUnchecked); the leave-one-out refits over
// integrity.leave_out_longest longest matches and the leave_out_strongest
// others whose linearised leave-one-out moves the pose most
// (LeaveOneOutShifts), when there are more than min_twin_free_matches
// (over every match, and then over the pairs among the
// leave_out_pairs_among that move the pose most alone, when
// leave_out_pairs_among > 1). Nothing runs when
// integrity is disabled or max_twin_shift_m is 0. `m2` is the M2 used for the
// fit (its prior and covariance are dropped: the image alone must hold).
SolutionSeparation MeasureSolutionSeparation(const M4Outcome& fit, const std::vector<Segment>& segments,
                                             const Camera& camera, const LinePoseOptions& m2,
                                             const IntegrityOptions& integrity, const FaceBorderOptions& face_border);

}  // namespace ulysse
