// Selected inversion: the entries of H^-1 on the pattern of H's sparse LDL^T factor (the
// Takahashi recursion), which holds H^-1's diagonal and every pair of parameters that share a
// factor. One factorisation gives the smoother's knot sigma and the global blocks' covariance.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <utility>
#include <vector>

namespace navfuse {
namespace smoother {

class SelectedInverse {
 public:
  // False when H is not positive definite (a pivot at or below min_pivot_ratio times the
  // largest: rank deficient at this precision).
  bool Compute(const Eigen::SparseMatrix<double>& h, double min_pivot_ratio = 1e-14);
  // The same for H given by its upper triangle, factored in a given fill-reducing order
  // (order[i]: where column i stands) rather than by a minimum degree search of its own.
  bool Compute(const Eigen::Map<const Eigen::SparseMatrix<double>>& upper,
               const std::vector<int>& order, double min_pivot_ratio = 1e-14);

  int size() const { return static_cast<int>(perm_.size()); }
  double Diagonal(int i) const { return zdiag_[perm_[i]]; }
  // (H^-1)(i, j); false (and *v untouched) when the pair is outside the factor's pattern.
  bool Entry(int i, int j, double* v) const;
  // a^T H^-1 a for a vector a given by its nonzero entries (index, value): one forward solve
  // with the factor, for a combination of parameters whose pairs lie outside the pattern.
  double Quadratic(const std::vector<std::pair<int, double>>& a) const;

 private:
  // From P H P^T = L D L^T (L unit lower, its diagonal skipped), perm[i]: where i stands.
  bool FromFactor(const Eigen::SparseMatrix<double>& l, const Eigen::VectorXd& d,
                  std::vector<int> perm, double min_pivot_ratio);
  std::vector<int> perm_;           // original index -> factor's index
  std::vector<int> outer_, inner_;  // the strictly lower pattern of L, column-major
  std::vector<double> l_, d_;       // L's values on that pattern, and D
  std::vector<double> z_, zdiag_;   // H^-1 on that pattern, and its diagonal
};

}  // namespace smoother
}  // namespace navfuse
