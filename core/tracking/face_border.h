#pragma once
// A segment matched to a model edge must be the edge's own, not a line
// printed, painted or taped inside one of its faces. Where the edge's faces
// that face the camera all lie on one side of it (VisibleEdge::face_side), its
// image is the outermost of the parallel lines there: of two candidates that
// run parallel and close, the one nearer the faces lies inside a face and is
// refused for that edge.
#include <vector>

#include "core/features/segment.h"
#include "core/scene/visibility.h"

namespace ulysse {

struct FaceBorderOptions {
  bool enabled = true;
  double min_gap_px = 1.5;   // perpendicular; closer is the same line seen twice
  double max_gap_px = 12;    // farther apart, they are not border and paint
  double max_angle_deg = 5;  // parallel
  double min_overlap_fraction = 0.5;  // along the two, of the shorter one's length
};

// Whether `outer` runs beside `inner` on the side of `edge` away from its faces
// (so that `inner` lies inside a face). False when the edge's faces are on both
// sides of it, or it has none.
bool RunsBeyond(const VisibleEdge& edge, const Segment& inner, const Segment& outer,
                const FaceBorderOptions& options);

// Which of `candidates` (indices into `segments`, each a candidate for
// `edge`) another of them runs beyond: (*inside)[i] for candidates[i]. Only
// candidates with may_be_outer[i] count as the line beyond (not one that
// another model edge explains better: the far side of a thin door seen
// edge-on). All false when the edge's faces are on both sides or it has none.
void MarkLinesInsideFace(const VisibleEdge& edge, const std::vector<Segment>& segments,
                         const FaceBorderOptions& options, const std::vector<int>& candidates,
                         const std::vector<char>& may_be_outer, std::vector<char>* inside);

}  // namespace ulysse
