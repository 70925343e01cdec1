#pragma once
// Real roots of a univariate polynomial on a bounded interval, by Sturm-chain
// isolation and safeguarded Newton refinement. Written for the degree-8
// polynomial of P3L: no allocation, a few microseconds at most.
namespace ulysse {

constexpr int kMaxPolynomialDegree = 16;

// c[0] + c[1] x + ... + c[degree] x^degree (Horner).
double EvaluatePolynomial(const double* c, int degree, double x);

// Writes the distinct real roots of the polynomial of coefficients c[0..degree]
// (increasing powers, degree <= kMaxPolynomialDegree) lying in [lo, hi] to
// roots[] (room for `degree` values), in increasing order, and returns their
// number. Leading coefficients below 1e-14 of the largest are dropped (the
// root near infinity they would give is outside any bounded interval). A
// polynomial that is zero (or constant) gives 0 roots; callers that care must
// test for the zero polynomial themselves. Roots of even multiplicity are
// found by Sturm counting alone (accuracy ~1e-12 of the interval).
int RealPolynomialRoots(const double* c, int degree, double lo, double hi, double* roots);

}  // namespace ulysse
