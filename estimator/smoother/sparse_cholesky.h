// A sparse Cholesky factorisation of a symmetric matrix given by its upper triangle in
// compressed columns (CHOLMOD, approximate minimum degree ordering, the dense columns last), whose
// symbolic analysis is kept while the pattern stays the same: the solves of a drive and their
// iterations factor one pattern with new values.
#pragma once

#include <memory>
#include <vector>

namespace navfuse {
namespace smoother {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  // Factors the n x n matrix with upper triangle (column_start, row_index, values); analyses
  // the pattern first where it differs from the last one's. False where it is not positive
  // definite (or CHOLMOD fails).
  bool Factor(const std::vector<int>& column_start, const std::vector<int>& row_index,
              const std::vector<double>& values);
  // x = A^-1 b with the last factor.
  bool Solve(const std::vector<double>& b, std::vector<double>* x);
  // Where each column of the analysed pattern stands in the factor's order (the sparse columns
  // in their fill-reducing order, the border last): an order for another factorisation of a
  // matrix of that pattern. Empty where (column_start, row_index) is not that pattern.
  std::vector<int> Order(const std::vector<int>& column_start,
                         const std::vector<int>& row_index) const;
  // Frees the factor, its analysis and workspaces (the next Factor analyses again).
  void Release();
  int analyses() const { return analyses_; }  // symbolic analyses done

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int analyses_ = 0;
};

}  // namespace smoother
}  // namespace navfuse
