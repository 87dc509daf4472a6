#include "estimator/smoother/selected_inverse.h"

#include <Eigen/SparseCholesky>
#include <algorithm>

namespace navfuse {
namespace smoother {

bool SelectedInverse::Compute(const Eigen::SparseMatrix<double>& h, double min_pivot_ratio) {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
  ldlt.compute(h);
  if (ldlt.info() != Eigen::Success) return false;
  const auto& perm = ldlt.permutationP().indices();
  return FromFactor(ldlt.matrixL().nestedExpression(), ldlt.vectorD(),
                    std::vector<int>(perm.data(), perm.data() + perm.size()), min_pivot_ratio);
}

bool SelectedInverse::Compute(const Eigen::Map<const Eigen::SparseMatrix<double>>& upper,
                              const std::vector<int>& order, double min_pivot_ratio) {
  const int n = static_cast<int>(upper.rows());
  if (static_cast<int>(order.size()) != n) return false;
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p(n);
  std::copy(order.begin(), order.end(), p.indices().data());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>
      ldlt;
  {
    Eigen::SparseMatrix<double> permuted(n, n);  // read in place by the factorisation: freed after
    permuted.selfadjointView<Eigen::Upper>() = upper.selfadjointView<Eigen::Upper>().twistedBy(p);
    ldlt.compute(permuted);
  }
  if (ldlt.info() != Eigen::Success) return false;
  return FromFactor(ldlt.matrixL().nestedExpression(), ldlt.vectorD(), order, min_pivot_ratio);
}

bool SelectedInverse::FromFactor(const Eigen::SparseMatrix<double>& l, const Eigen::VectorXd& d,
                                 std::vector<int> perm, double min_pivot_ratio) {
  const int n = static_cast<int>(d.size());
  const double dmax = n > 0 ? d.cwiseAbs().maxCoeff() : 0.0;
  for (int c = 0; c < n; ++c)
    if (!(d[c] > min_pivot_ratio * dmax)) return false;
  // The strictly lower pattern of the unit lower L (a stored diagonal skipped), rows sorted.
  outer_.assign(n + 1, 0);
  inner_.clear();
  std::vector<double>& val = l_;
  val.clear();
  inner_.reserve(l.nonZeros());
  val.reserve(l.nonZeros());
  for (int c = 0; c < n; ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(l, c); it; ++it) {
      if (it.row() <= c) continue;
      inner_.push_back(static_cast<int>(it.row()));
      val.push_back(it.value());
    }
    outer_[c + 1] = static_cast<int>(inner_.size());
  }
  // Z = (P H P^T)^-1 on that pattern, columns from the last: with R the rows of column c,
  //   Z(R, c) = -Z(R, R) L(R, c),  Z(c, c) = 1 / d_c - L(R, c)^T Z(R, c).
  // Z(R, R) is read column by column: for i in R, column i's pattern holds every k in R
  // below i (the elimination tree's fill), so one merge walk finds them.
  z_.assign(inner_.size(), 0.0);
  zdiag_.assign(n, 0.0);
  std::vector<double> acc;
  for (int c = n - 1; c >= 0; --c) {
    const int b = outer_[c], e = outer_[c + 1];
    acc.assign(e - b, 0.0);
    for (int a = b; a < e; ++a) {
      const int i = inner_[a];
      acc[a - b] += val[a] * zdiag_[i];
      int p = outer_[i];
      const int pe = outer_[i + 1];
      for (int q = a + 1; q < e; ++q) {
        const int k = inner_[q];
        while (p < pe && inner_[p] < k) ++p;
        if (p == pe) break;
        if (inner_[p] != k) continue;
        const double zki = z_[p];
        acc[a - b] += val[q] * zki;
        acc[q - b] += val[a] * zki;
      }
    }
    double sum = 0;
    for (int a = b; a < e; ++a) {
      z_[a] = -acc[a - b];
      sum += val[a] * z_[a];
    }
    zdiag_[c] = 1.0 / d[c] - sum;
  }
  perm_ = std::move(perm);
  d_.assign(d.data(), d.data() + n);
  return true;
}

double SelectedInverse::Quadratic(const std::vector<std::pair<int, double>>& a) const {
  // P H P^T = L D L^T: a^T H^-1 a = y^T D^-1 y with L y = P a.
  const int n = size();
  std::vector<double> y(n, 0.0);
  for (const auto& [i, v] : a) y[perm_[i]] += v;
  double q = 0;
  for (int c = 0; c < n; ++c) {
    if (y[c] == 0) continue;
    for (int k = outer_[c]; k < outer_[c + 1]; ++k) y[inner_[k]] -= l_[k] * y[c];
    q += y[c] * y[c] / d_[c];
  }
  return q;
}

bool SelectedInverse::Entry(int i, int j, double* v) const {
  int r = perm_[i], c = perm_[j];
  if (r == c) {
    *v = zdiag_[r];
    return true;
  }
  if (r < c) std::swap(r, c);
  const auto b = inner_.begin() + outer_[c], e = inner_.begin() + outer_[c + 1];
  const auto it = std::lower_bound(b, e, r);
  if (it == e || *it != r) return false;
  *v = z_[it - inner_.begin()];
  return true;
}

}  // namespace smoother
}  // namespace navfuse
