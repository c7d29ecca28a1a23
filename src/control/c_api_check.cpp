#include "c_api_check.hpp"

namespace keepout::capi {

MessageBuffer& MessageBuffer::text(const char* s) {
  if (!out_ || size_ == 0) return *this;
  for (; *s && length_ + 1 < size_; ++s) out_[length_++] = *s;
  out_[length_] = '\0';
  return *this;
}

MessageBuffer& MessageBuffer::integer(long v) {
  char digits[24];
  int n = 0;
  // The magnitude as unsigned: -LONG_MIN does not fit a long.
  unsigned long a = v < 0 ? 0ul - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
  do {
    digits[n++] = static_cast<char>('0' + a % 10);
    a /= 10;
  } while (a > 0);
  if (v < 0) digits[n++] = '-';
  char ordered[24];
  for (int i = 0; i < n; ++i) ordered[i] = digits[n - 1 - i];
  ordered[n] = '\0';
  return text(ordered);
}

MessageBuffer& MessageBuffer::vector(const double v[3]) {
  return text("[").number(v[0]).text(", ").number(v[1]).text(", ").number(v[2]).text("]");
}

MessageBuffer FieldCheck::begin(Field f) {
  ok_ = false;
  MessageBuffer m(error_, size_);
  m.text(type_).text(".").text(f.head);
  if (f.index >= 0) m.text("[").integer(f.index).text("]");
  return m.text(f.tail);
}

void FieldCheck::number(const Field& f, double v, double lo, double hi, bool lo_open, bool hi_open, const char* allowed) {
  if (!ok_) return;
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  if (!(std::isfinite(v) && above && below)) begin(f).text(" = ").number(v).text(": must be ").text(allowed);
}

void FieldCheck::holds(const Field& f, double v, bool good, const char* allowed) {
  if (ok_ && !(std::isfinite(v) && good)) begin(f).text(" = ").number(v).text(": must be ").text(allowed);
}

void FieldCheck::gain(const Field& f, double v, GainDomain d) {
  switch (d) {
    case GainDomain::Positive: return positive(f, v);
    case GainDomain::NonNegative: return nonNegative(f, v);
    case GainDomain::OpenUnit: return number(f, v, 0.0, 1.0, true, true, "in (0, 1)");
    case GainDomain::AboveOne: return number(f, v, 1.0, INFINITY, true, true, "finite and > 1");
  }
}

void FieldCheck::flag(const Field& f, std::int32_t v) {
  if (ok_ && v != 0 && v != 1) begin(f).text(" = ").integer(v).text(": must be 0 or 1");
}

void FieldCheck::within(const Field& f, std::int32_t v, std::int32_t lo, std::int32_t hi, const char* allowed) {
  if (ok_ && (v < lo || v > hi)) begin(f).text(" = ").integer(v).text(": must be ").text(allowed);
}

void FieldCheck::finiteVector(const Field& f, const Vec3& v) {
  const double a[3] = {v[0], v[1], v[2]};
  if (ok_ && !v.allFinite()) begin(f).text(" = ").vector(a).text(": must be finite");
}

void FieldCheck::vector(const Field& f, const Vec3& v, const char* allowed, bool positive_components) {
  if (!ok_) return;
  // The norm must be finite too: the C++ side normalises these vectors.
  const bool good =
      v.allFinite() && std::isfinite(v.norm()) && (positive_components ? v.minCoeff() > 0.0 : v.norm() > 0.0);
  const double a[3] = {v[0], v[1], v[2]};
  if (!good) begin(f).text(" = ").vector(a).text(": must be ").text(allowed);
}

// Symmetric to tol::kInertiaSymmetry (as the scenario loader asks) and
// positive-definite. The eigen-solver is fixed-size: it allocates nothing.
void FieldCheck::inertia(const Field& f, const Mat3& J) {
  if (!ok_) return;
  if (!J.allFinite()) return static_cast<void>(begin(f).text(": must be finite"));
  const double scale = J.cwiseAbs().maxCoeff();
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > tol::kInertiaSymmetry * scale)
    return static_cast<void>(
        begin(f).text(": must be symmetric (|J - J^T| <= ").number(tol::kInertiaSymmetry, 6).text(" |J|)"));
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(J, Eigen::EigenvaluesOnly);
  const double smallest = eig.eigenvalues().minCoeff();
  if (!(smallest > 0.0))
    begin(f).text(": must be positive-definite (smallest eigenvalue ").number(smallest).text(")");
}

}  // namespace keepout::capi
