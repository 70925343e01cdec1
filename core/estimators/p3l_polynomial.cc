#include "core/estimators/p3l_polynomial.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace ulysse {

double EvaluatePolynomial(const double* c, int degree, double x) {
  double v = c[degree];
  for (int i = degree - 1; i >= 0; --i) v = v * x + c[i];
  return v;
}

namespace {

struct Poly {
  double c[kMaxPolynomialDegree + 1];
  int degree = 0;
};

double MaxAbs(const Poly& p) {
  double m = 0;
  for (int i = 0; i <= p.degree; ++i) m = std::max(m, std::abs(p.c[i]));
  return m;
}

// Drops leading coefficients below `tol` (absolute); returns false when all
// coefficients are below it (the zero polynomial, numerically).
bool Trim(Poly* p, double tol) {
  while (p->degree > 0 && std::abs(p->c[p->degree]) <= tol) --p->degree;
  return std::abs(p->c[p->degree]) > tol;
}

// Positive scaling keeps a Sturm chain a Sturm chain and avoids under/overflow.
void Normalize(Poly* p) {
  const double m = MaxAbs(*p);
  if (m > 0) {
    for (int i = 0; i <= p->degree; ++i) p->c[i] /= m;
  }
}

struct SturmChain {
  Poly p[kMaxPolynomialDegree + 1];
  int size = 0;

  int SignChanges(double x) const {
    int changes = 0;
    double last = 0;
    for (int k = 0; k < size; ++k) {
      const double v = EvaluatePolynomial(p[k].c, p[k].degree, x);
      if (v == 0) continue;  // zeros do not count (Sturm's theorem)
      if (last != 0 && ((v > 0) != (last > 0))) ++changes;
      last = v;
    }
    return changes;
  }
};

// p_0 = p, p_1 = p', p_{k+1} = -(p_{k-1} mod p_k), until the remainder
// vanishes (numerically: below 1e-12 of the dividend).
void BuildSturmChain(const Poly& p, SturmChain* chain) {
  chain->p[0] = p;
  Normalize(&chain->p[0]);
  chain->size = 1;
  if (p.degree == 0) return;
  Poly d;
  d.degree = p.degree - 1;
  for (int i = 1; i <= p.degree; ++i) d.c[i - 1] = i * chain->p[0].c[i];
  Normalize(&d);
  chain->p[1] = d;
  chain->size = 2;
  while (chain->p[chain->size - 1].degree > 0) {
    const Poly& a = chain->p[chain->size - 2];
    const Poly& b = chain->p[chain->size - 1];
    Poly r = a;
    for (int k = a.degree - b.degree; k >= 0; --k) {
      const double q = r.c[b.degree + k] / b.c[b.degree];
      for (int i = 0; i <= b.degree; ++i) r.c[i + k] -= q * b.c[i];
      r.c[b.degree + k] = 0;
    }
    r.degree = std::max(b.degree - 1, 0);
    if (!Trim(&r, 1e-12 * MaxAbs(a))) break;  // b is the gcd: multiple roots
    for (int i = 0; i <= r.degree; ++i) r.c[i] = -r.c[i];
    Normalize(&r);
    chain->p[chain->size++] = r;
  }
}

// Single root in [a, b] where p changes sign: Newton steps kept inside the
// bracket, bisection whenever Newton leaves it or stalls.
double RefineBracketed(const Poly& p, const Poly& dp, double a, double b, double fa) {
  double x = 0.5 * (a + b);
  for (int it = 0; it < 100; ++it) {
    const double f = EvaluatePolynomial(p.c, p.degree, x);
    if (f == 0) return x;
    if ((f > 0) == (fa > 0)) {
      a = x;
      fa = f;
    } else {
      b = x;
    }
    const double df = EvaluatePolynomial(dp.c, dp.degree, x);
    double next = df != 0 ? x - f / df : 0.5 * (a + b);
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    const double step = std::abs(next - x);
    x = next;
    if (step <= 1e-15 * (1 + std::abs(x)) || b - a <= 1e-15 * (1 + std::abs(x))) break;
  }
  return x;
}

}  // namespace

int RealPolynomialRoots(const double* coeffs, int degree, double lo, double hi, double* roots) {
  if (degree < 1 || degree > kMaxPolynomialDegree || !(lo < hi)) return 0;
  Poly p;
  p.degree = degree;
  std::copy(coeffs, coeffs + degree + 1, p.c);
  const double scale = MaxAbs(p);
  if (!(scale > 0) || !std::isfinite(scale)) return 0;
  Trim(&p, 1e-14 * scale);
  if (p.degree == 0) return 0;
  Normalize(&p);

  Poly dp;
  dp.degree = p.degree - 1;
  for (int i = 1; i <= p.degree; ++i) dp.c[i - 1] = i * p.c[i];

  SturmChain chain;
  BuildSturmChain(p, &chain);

  struct Interval {
    double a, b;
    int ca, cb;  // sign changes at a and b
  };
  Interval stack[4 * kMaxPolynomialDegree + 8];
  int top = 0, found = 0;
  stack[top++] = {lo, hi, chain.SignChanges(lo), chain.SignChanges(hi)};
  while (top > 0) {
    const Interval iv = stack[--top];
    const int n = iv.ca - iv.cb;
    if (n <= 0) continue;
    const double fa = EvaluatePolynomial(p.c, p.degree, iv.a);
    const double fb = EvaluatePolynomial(p.c, p.degree, iv.b);
    const double width = iv.b - iv.a;
    if (n == 1 && ((fa > 0) != (fb > 0) || fa == 0 || fb == 0)) {
      if (found < degree) {
        if (fa == 0) {
          roots[found++] = iv.a;
        } else if (fb == 0) {
          roots[found++] = iv.b;
        } else {
          roots[found++] = RefineBracketed(p, dp, iv.a, iv.b, fa);
        }
      }
      continue;
    }
    if (width <= 1e-13 * (1 + std::abs(iv.a)) || top + 2 > static_cast<int>(std::size(stack))) {
      // Clustered or multiple roots: one representative.
      if (found < degree) roots[found++] = 0.5 * (iv.a + iv.b);
      continue;
    }
    const double mid = 0.5 * (iv.a + iv.b);
    const int cm = chain.SignChanges(mid);
    // Upper half first on the stack so that the lower half pops first.
    stack[top++] = {mid, iv.b, cm, iv.cb};
    stack[top++] = {iv.a, mid, iv.ca, cm};
  }
  std::sort(roots, roots + found);
  return found;
}

}  // namespace ulysse
