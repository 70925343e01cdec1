#pragma once
// M1's special case: two of the three model lines are parallel (common in
// CAD sites: door jambs, wall corners). The shared direction must then lie in
// both of their interpretation planes, so it is the planes' intersection line
// (a vanishing direction); the third line fixes the remaining rotation about
// it in closed form: up to 2 rotations for each of the 2 signs of the
// direction. The translation is linear as in the general case.
#include <vector>

#include "core/estimators/p3l.h"

namespace ulysse {

// Lines `i` and `j` of `problem` are parallel, `k` is not; `v` and `n` are the
// unit directions and normals. Appends solutions to *cam_from_world and
// returns their number, or -1 when the two parallel lines lie on one image
// line (their planes coincide: the direction is not determined).
int SolveP3LTwoParallel(const P3LProblem& problem, const std::array<Vector3, 3>& v,
                        const std::array<Vector3, 3>& n, int i, int j, int k,
                        const Matrix3& planes_inverse, std::vector<Rigid3>* cam_from_world);

}  // namespace ulysse
