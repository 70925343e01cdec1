#include "core/features/polyline_fit.h"

#include <algorithm>
#include <cmath>

#include "core/features/detector_util.h"

namespace ulysse {
namespace {

// TLS on a subset given by a predicate; returns false with fewer than 2 points.
template <typename Keep>
bool FitSubset(const std::vector<Vector2>& p, int first, int last, Keep keep, LineFit* fit) {
  double sx = 0, sy = 0;
  int n = 0;
  for (int i = first; i <= last; ++i)
    if (keep(i)) sx += p[i].x(), sy += p[i].y(), ++n;
  if (n < 2) return false;
  const double mx = sx / n, my = sy / n;
  double cxx = 0, cxy = 0, cyy = 0;
  for (int i = first; i <= last; ++i) {
    if (!keep(i)) continue;
    const double dx = p[i].x() - mx, dy = p[i].y() - my;
    cxx += dx * dx, cxy += dx * dy, cyy += dy * dy;
  }
  // Major axis of the 2x2 scatter matrix, in closed form.
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  fit->centroid = Vector2(mx, my);
  fit->direction = Vector2(std::cos(angle), std::sin(angle));
  const Vector2 normal(-fit->direction.y(), fit->direction.x());
  fit->max_residual = 0;
  for (int i = first; i <= last; ++i)
    if (keep(i))
      fit->max_residual = std::max(fit->max_residual, std::abs(normal.dot(p[i] - fit->centroid)));
  return true;
}

double ChordDistance(const Vector2& a, const Vector2& b, const Vector2& q) {
  const Vector2 d = b - a;
  const double len = d.norm();
  if (len < 1e-9) return (q - a).norm();
  return std::abs(d.x() * (q.y() - a.y()) - d.y() * (q.x() - a.x())) / len;
}

void SplitMergeOpen(const std::vector<Vector2>& p, double tolerance, SplitScratch* scratch,
                    std::vector<std::pair<int, int>>* merged) {
  merged->clear();
  if (p.size() < 2) return;
  // Split, depth first with an explicit stack, left pieces first so the output is ordered.
  std::vector<std::pair<int, int>>& stack = scratch->stack;
  std::vector<std::pair<int, int>>& pieces = scratch->split;
  stack.assign(1, {0, static_cast<int>(p.size()) - 1});
  pieces.clear();
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    int worst = -1;
    double worst_d = tolerance;
    for (int k = i + 1; k < j; ++k) {
      const double d = ChordDistance(p[i], p[j], p[k]);
      if (d > worst_d) worst_d = d, worst = k;
    }
    if (worst < 0) {
      pieces.emplace_back(i, j);
    } else {
      stack.emplace_back(worst, j);
      stack.emplace_back(i, worst);
    }
  }
  // Merge: the chord test over-splits slightly curved or noisy runs; keep the
  // union of two neighbours when a fitted line still holds all their points.
  for (const auto& piece : pieces) {
    if (!merged->empty()) {
      LineFit fit = FitLine(p, merged->back().first, piece.second);
      if (fit.max_residual <= tolerance) {
        merged->back().second = piece.second;
        continue;
      }
    }
    merged->push_back(piece);
  }
}

}  // namespace

LineFit FitLine(const std::vector<Vector2>& points, int first, int last) {
  LineFit fit;
  FitSubset(points, first, last, [](int) { return true; }, &fit);
  return fit;
}

void SplitAndMerge(std::vector<Vector2>* points, double tolerance, bool closed, SplitScratch* scratch,
                   std::vector<std::pair<int, int>>* pieces) {
  SplitMergeOpen(*points, tolerance, scratch, pieces);
  if (!closed || pieces->size() < 2) return;
  // The start of a closed curve is arbitrary: if the last and first pieces are
  // one straight run, restart the curve at a break point and do it again.
  std::vector<Vector2>& run = scratch->run;
  run.assign(points->begin() + pieces->back().first, points->end());
  run.insert(run.end(), points->begin(), points->begin() + pieces->front().second + 1);
  if (FitLine(run, 0, static_cast<int>(run.size()) - 1).max_residual > tolerance) return;
  std::rotate(points->begin(), points->begin() + pieces->front().second, points->end());
  SplitMergeOpen(*points, tolerance, scratch, pieces);
}

Segment FitSegment(const std::vector<Vector2>& p, int first, int last, double inlier_px) {
  LineFit fit = FitLine(p, first, last);
  // Measured against the first fit, also while `fit` takes the refit.
  const LineFit first_fit = fit;
  const Vector2 normal(-first_fit.direction.y(), first_fit.direction.x());
  auto inlier = [&](int i) { return std::abs(normal.dot(p[i] - first_fit.centroid)) <= inlier_px; };
  LineFit refit;
  if (FitSubset(p, first, last, inlier, &refit)) fit = refit;
  int a = first, b = last;
  while (a < b && !inlier(a)) ++a;
  while (b > a && !inlier(b)) --b;
  const Vector2 p1 = fit.centroid + fit.direction.dot(p[a] - fit.centroid) * fit.direction;
  const Vector2 p2 = fit.centroid + fit.direction.dot(p[b] - fit.centroid) * fit.direction;
  return MakeSegment(p1, p2);
}

}  // namespace ulysse
