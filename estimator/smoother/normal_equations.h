// The normal equations of a ceres::Problem: each residual block's Jacobian, robust weight
// applied as Ceres applies it, summed into the gradient J^T r and into the upper triangle of
// J^T J, stored column by column (CHOLMOD's compressed sparse columns) in a pattern fixed when
// the layout is made. Constant blocks have no columns; a block with a manifold has its tangent
// columns (the ambient Jacobian times the manifold's PlusJacobian); a block no residual reaches
// has none (Ceres leaves it out too) and stays put.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <vector>

namespace navfuse {
namespace smoother {

class NormalEquations {
 public:
  // The layout of problem's current residual and parameter blocks (the pattern of J^T J).
  explicit NormalEquations(const ceres::Problem& problem);

  int num_columns() const { return num_columns_; }
  // Each block with columns: its values, first column and tangent size.
  struct Columns {
    const double* values;
    int column, tangent;
  };
  std::vector<Columns> BlockColumns() const;
  int num_residuals() const { return num_residuals_; }
  // J^T J's upper triangle: column c's rows are row_index[column_start[c] .. column_start[c+1]),
  // ascending, the diagonal last.
  const std::vector<int>& column_start() const { return column_start_; }
  const std::vector<int>& row_index() const { return row_index_; }

  // Cost (Ceres' 1/2 sum of rho) at the blocks' current values; false where a residual block
  // could not be evaluated.
  bool Cost(double* cost) const;
  // Cost, gradient and J^T J's values (in row_index's order) at the blocks' current values.
  bool Linearize(double* cost, std::vector<double>* gradient, std::vector<double>* jtj) const;

  // The blocks' values as one vector (ambient sizes), and back.
  std::vector<double> Values() const;
  void SetValues(const std::vector<double>& values) const;
  // Moves every block by delta (tangent columns) from values, through its manifold's Plus.
  void SetValuesPlus(const std::vector<double>& values, const std::vector<double>& delta) const;

 private:
  struct Block {
    double* values;
    int ambient;
    int tangent;
    int column;  // its first tangent column
    const ceres::Manifold* manifold;
  };
  struct Term {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    int first;       // its parameters at parameters_[first ..], their blocks at block_[first ..]
    int size;        // number of parameter blocks
    int first_pair;  // its (a <= b) parameter pairs' offsets start here in pair_offset_
  };
  bool Evaluate(bool jacobians, double* cost, std::vector<double>* gradient,
                std::vector<double>* jtj) const;
  int AddBlock(const ceres::Problem& problem, double* values);  // its index, or -1: constant
  void MakePattern();

  std::vector<Block> blocks_;
  std::vector<Term> terms_;
  std::vector<double*> parameters_;
  std::vector<int> block_;  // index into blocks_, -1 for a constant block
  int num_columns_ = 0, num_residuals_ = 0, max_residuals_ = 0, max_ambient_ = 0;
  std::vector<int> column_start_, row_index_;
  // For each term's pair of parameters a <= b (every pair, constant ones unused): the offset of
  // the lower block's first row inside each column of the higher block.
  std::vector<int> pair_offset_;
};

}  // namespace smoother
}  // namespace navfuse
