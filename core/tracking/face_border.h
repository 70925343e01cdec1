#pragma once
// A segment matched to a model edge must be the edge's own, not a line
// printed, painted or taped inside one of its faces. Where the edge's faces
// that face the camera all lie on one side of it (VisibleEdge::face_side), its
// image is the outermost of the parallel lines there: of two candidates that
// run parallel and close, the one nearer the faces lies inside a face and is
// refused for that edge. With refuse_bands (on by default), a line
// that bounds a thin band lying inside one of the edge's faces (paint, tape, a
// groove: two parallel lines whose gradients point opposite ways) is not the
// edge's own either, unless the band's other side is another edge's (a door
// frame, a plank seen from the front).
#include <vector>

#include "core/features/segment.h"
#include "core/scene/visibility.h"

namespace ulysse {

struct FaceBorderOptions {
  bool enabled = true;
  double min_gap_px = 1.5;   // perpendicular; closer is the same line seen twice
  // Farther apart, they are not border and paint. 16 since 2026-12-22 (was
  // 12): a 2 cm stripe 0.9 m away is 15 px wide (airlock-550, frame 19: its
  // far side matched for the panel's unseen border, OK 4.7 cm off).
  double max_gap_px = 16;
  double max_angle_deg = 5;  // parallel
  double min_overlap_fraction = 0.5;  // along the two, of the shorter one's length
  // Refuse the sides of thin bands (FindBandPartners; the gap, angle and
  // overlap limits above). An edge whose border is not seen, with a stripe
  // beside it, is then left unmatched (a door as grey as its wall, a stripe
  // inside it: the stripe's two sides were its only candidates). On by
  // default since 2026-12-22: on nine seed sets of g (43200 frames) it gave
  // 0 wrong-OK frames as off did and 74 more successful frames, though not
  // on every set (fewer on two, among them the set rendered after the
  // choice; bench/README.md, "thin bands, again"); when first tried
  // (12-17), before the twin and separation checks, it added wrong-OK
  // frames on new seeds, which those checks now stop.
  bool refuse_bands = true;
  // The band test spares an edge matched at the previous step (its gradient
  // test holds that match's polarity) only when a frame that passed its
  // checks stands behind the match (MatchedEdge::polarity_doubtful). true:
  // every such edge, as before 2026-12-23, when a stripe's side matched while
  // the pose was in doubt was held frame after frame (airlock-610 with paint
  // at 75 %: 53 of 80 frames right; now 75).
  bool spare_doubtful_matches = false;
  // A band's two sides part the same surfaces (a stripe on a face): their
  // gradient magnitudes agree within this ratio. A border with a print line of
  // another contrast inside it is no band.
  double max_band_contrast_ratio = 1.5;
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

// Whether two lines' image gradients point opposite ways (a band brighter or
// darker than both sides lies between them). False when either is unknown.
bool OppositePolarity(const Segment& a, const Segment& b);

// For each segment, the other side of the thin band it bounds, or -1: the two
// run parallel and overlap, min_gap_px..max_gap_px apart, with opposite
// polarity and contrasts within max_band_contrast_ratio, and each is the
// other's nearest such line. Of a border with a stripe inside its face the
// stripe's two sides pair (the stripe is narrower than its inset) and the
// border stays free. Empty when !refuse_bands.
// O(n log n + pairs of nearly parallel segments).
std::vector<int> FindBandPartners(const std::vector<Segment>& segments, const FaceBorderOptions& options);

// For each of `which` (indices into `segments`, the matched ones): whether a
// segment not in `which` runs parallel and close beside it (the gap, angle and
// overlap limits of `options`): a line that another line could stand in for
// (a stripe's other side, a border's paint), the match a choice between two.
std::vector<char> HasParallelTwin(const std::vector<Segment>& segments, const std::vector<int>& which,
                                  const FaceBorderOptions& options);
// Whether `other` lies beside `line` on a side of `edge` where one of its
// camera-facing faces is (either side of a crease; never for a free line).
bool OnFaceSide(const VisibleEdge& edge, const Segment& line, const Segment& other);

}  // namespace ulysse
