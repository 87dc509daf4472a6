#include "estimator/smoother/normal_equations.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace navfuse {
namespace smoother {
namespace {

// Ceres' robust correction (ceres/internal/corrector.cc, Triggs et al.): the residual and
// Jacobian scaled so that Gauss-Newton on them is Newton on rho's second-order model.
struct Corrector {
  double sqrt_rho1 = 1, residual_scaling = 1, alpha_sq_norm = 0;
  Corrector(double sq_norm, const double rho[3]) {
    sqrt_rho1 = std::sqrt(rho[1]);
    residual_scaling = sqrt_rho1;
    if (sq_norm == 0.0 || rho[2] <= 0.0) return;
    const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * sq_norm * rho[2] / rho[1]);
    residual_scaling = sqrt_rho1 / (1 - alpha);
    alpha_sq_norm = alpha / sq_norm;
  }
  // jacobian: rows x cols, row major; r the uncorrected residuals.
  void CorrectJacobian(int rows, int cols, const double* r, double* jacobian) const {
    if (alpha_sq_norm == 0.0) {
      for (int k = 0; k < rows * cols; ++k) jacobian[k] *= sqrt_rho1;
      return;
    }
    for (int c = 0; c < cols; ++c) {
      double rj = 0;
      for (int k = 0; k < rows; ++k) rj += r[k] * jacobian[k * cols + c];
      for (int k = 0; k < rows; ++k)
        jacobian[k * cols + c] = sqrt_rho1 * (jacobian[k * cols + c] - alpha_sq_norm * r[k] * rj);
    }
  }
};

}  // namespace

NormalEquations::NormalEquations(const ceres::Problem& problem) {
  // Blocks in the order the residual blocks first reach them: the order they were built in
  // (GetParameterBlocks' is their addresses', which differs from run to run).
  std::unordered_map<const double*, int> index;
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  terms_.reserve(ids.size());
  std::vector<double*> term_parameters;
  int pairs = 0;
  for (ceres::ResidualBlockId id : ids) {
    problem.GetParameterBlocksForResidualBlock(id, &term_parameters);
    const int n = static_cast<int>(term_parameters.size());
    Term t{problem.GetCostFunctionForResidualBlock(id), problem.GetLossFunctionForResidualBlock(id),
           static_cast<int>(parameters_.size()), n, pairs};
    pairs += n * (n + 1) / 2;
    for (double* p : term_parameters) {
      auto it = index.find(p);
      if (it == index.end()) it = index.emplace(p, AddBlock(problem, p)).first;
      parameters_.push_back(p);
      block_.push_back(it->second);
    }
    num_residuals_ += t.cost->num_residuals();
    max_residuals_ = std::max(max_residuals_, t.cost->num_residuals());
    terms_.push_back(t);
  }
  pair_offset_.assign(pairs, -1);
  MakePattern();
}

int NormalEquations::AddBlock(const ceres::Problem& problem, double* p) {
  const int ambient = problem.ParameterBlockSize(p);
  max_ambient_ = std::max(max_ambient_, ambient);
  if (problem.IsParameterBlockConstant(p)) return -1;
  const ceres::Manifold* m = problem.GetManifold(p);
  const int tangent = m ? m->TangentSize() : ambient;
  if (tangent == 0) return -1;
  blocks_.push_back({p, ambient, tangent, -1, m});
  return static_cast<int>(blocks_.size()) - 1;
}

void NormalEquations::MakePattern() {
  // The terms of each block (compressed rows).
  std::vector<int> first(blocks_.size() + 1, 0);
  for (int b : block_)
    if (b >= 0) ++first[b + 1];
  for (size_t b = 0; b < blocks_.size(); ++b) {
    blocks_[b].column = num_columns_;
    num_columns_ += blocks_[b].tangent;
    first[b + 1] += first[b];
  }
  std::vector<int> term_of(first.back()), fill(first.begin(), first.end() - 1);
  for (size_t t = 0; t < terms_.size(); ++t)
    for (int k = terms_[t].first; k < terms_[t].first + terms_[t].size; ++k)
      if (block_[k] >= 0) term_of[fill[block_[k]]++] = static_cast<int>(t);
  // Column block j's rows: the blocks i <= j its terms share, ascending (j last); offset[i] is
  // where block i's rows start in j's columns.
  column_start_.assign(num_columns_ + 1, 0);
  row_index_.clear();
  std::vector<int> mark(blocks_.size(), -1), offset(blocks_.size(), 0), rows;
  for (size_t j = 0; j < blocks_.size(); ++j) {
    const Block& bj = blocks_[j];
    rows.clear();
    for (int q = first[j]; q < first[j + 1]; ++q) {
      const Term& t = terms_[term_of[q]];
      for (int k = t.first; k < t.first + t.size; ++k) {
        const int i = block_[k];
        if (i < 0 || i > static_cast<int>(j) || mark[i] == static_cast<int>(j)) continue;
        mark[i] = static_cast<int>(j);
        rows.push_back(i);
      }
    }
    std::sort(rows.begin(), rows.end());
    int above = 0;
    for (int i : rows) {
      offset[i] = above;
      if (i != static_cast<int>(j)) above += blocks_[i].tangent;
    }
    for (int t = 0; t < bj.tangent; ++t) {
      for (int i : rows) {
        const Block& bi = blocks_[i];
        const int n = i == static_cast<int>(j) ? t + 1 : bi.tangent;
        for (int u = 0; u < n; ++u) row_index_.push_back(bi.column + u);
      }
      column_start_[bj.column + t + 1] = static_cast<int>(row_index_.size());
    }
    // The offsets of the terms' pairs whose higher block is j.
    for (int q = first[j]; q < first[j + 1]; ++q) {
      const Term& t = terms_[term_of[q]];
      int pj = 0;
      while (block_[t.first + pj] != static_cast<int>(j)) ++pj;
      for (int a = 0; a < t.size; ++a) {
        const int i = block_[t.first + a];
        if (i < 0 || i > static_cast<int>(j)) continue;
        const int lo = std::min(a, pj), hi = std::max(a, pj);
        pair_offset_[t.first_pair + lo * t.size - lo * (lo - 1) / 2 + (hi - lo)] = offset[i];
      }
    }
  }
}

bool NormalEquations::Cost(double* cost) const { return Evaluate(false, cost, nullptr, nullptr); }

bool NormalEquations::Linearize(double* cost, std::vector<double>* gradient,
                                std::vector<double>* jtj) const {
  return Evaluate(true, cost, gradient, jtj);
}

bool NormalEquations::Evaluate(bool jacobians, double* cost, std::vector<double>* gradient,
                               std::vector<double>* jtj) const {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<double> r(max_residuals_);
  std::vector<std::vector<double>> ambient, tangent;
  std::vector<double*> jac_ptr;
  std::vector<const double*> tan_ptr;
  RowMatrix plus;
  *cost = 0;
  if (jacobians) {
    gradient->assign(num_columns_, 0.0);
    jtj->assign(row_index_.size(), 0.0);
  }
  for (const Term& t : terms_) {
    const int m = t.cost->num_residuals();
    const size_t n = t.size;
    double* const* params = parameters_.data() + t.first;
    const int* block = block_.data() + t.first;
    if (jacobians && ambient.size() < n) {
      ambient.resize(n, std::vector<double>(max_residuals_ * max_ambient_));
      tangent.resize(n, std::vector<double>(max_residuals_ * max_ambient_));
    }
    jac_ptr.assign(n, nullptr);
    if (jacobians)
      for (size_t a = 0; a < n; ++a)
        if (block[a] >= 0) jac_ptr[a] = ambient[a].data();
    if (!t.cost->Evaluate(params, r.data(), jacobians ? jac_ptr.data() : nullptr)) return false;
    double sq = 0;
    for (int k = 0; k < m; ++k) sq += r[k] * r[k];
    if (!std::isfinite(sq)) return false;
    double rho[3] = {sq, 1.0, 0.0};
    if (t.loss) t.loss->Evaluate(sq, rho);
    *cost += 0.5 * rho[0];
    if (!jacobians) continue;
    const Corrector corrector(sq, rho);
    tan_ptr.assign(n, nullptr);
    for (size_t a = 0; a < n; ++a) {
      if (!jac_ptr[a]) continue;
      const Block& b = blocks_[block[a]];
      double* jt = jac_ptr[a];
      if (b.manifold) {
        plus.resize(b.ambient, b.tangent);
        b.manifold->PlusJacobian(b.values, plus.data());
        Eigen::Map<RowMatrix>(tangent[a].data(), m, b.tangent) =
            Eigen::Map<const RowMatrix>(jt, m, b.ambient) * plus;
        jt = tangent[a].data();
      }
      if (t.loss) corrector.CorrectJacobian(m, b.tangent, r.data(), jt);
      tan_ptr[a] = jt;
    }
    if (t.loss)
      for (int k = 0; k < m; ++k) r[k] *= corrector.residual_scaling;
    int pair = t.first_pair;
    for (size_t a = 0; a < n; ++a) {
      if (block[a] < 0) {
        pair += static_cast<int>(n - a);
        continue;
      }
      const Block& ba = blocks_[block[a]];
      for (int u = 0; u < ba.tangent; ++u) {
        double s = 0;
        for (int k = 0; k < m; ++k) s += tan_ptr[a][k * ba.tangent + u] * r[k];
        (*gradient)[ba.column + u] += s;
      }
      for (size_t b = a; b < n; ++b) {
        const int off = pair_offset_[pair++];
        if (block[b] < 0) continue;
        const bool a_low = block[a] <= block[b];
        const Block& lo = a_low ? ba : blocks_[block[b]];
        const Block& hi = a_low ? blocks_[block[b]] : ba;
        const double* jl = a_low ? tan_ptr[a] : tan_ptr[b];
        const double* jh = a_low ? tan_ptr[b] : tan_ptr[a];
        for (int th = 0; th < hi.tangent; ++th) {
          double* out = jtj->data() + column_start_[hi.column + th] + off;
          const int rows = a == b ? th + 1 : lo.tangent;
          for (int tl = 0; tl < rows; ++tl) {
            double s = 0;
            for (int k = 0; k < m; ++k) s += jl[k * lo.tangent + tl] * jh[k * hi.tangent + th];
            out[tl] += s;
          }
        }
      }
    }
  }
  return true;
}

std::vector<NormalEquations::Columns> NormalEquations::BlockColumns() const {
  std::vector<Columns> c;
  c.reserve(blocks_.size());
  for (const Block& b : blocks_) c.push_back({b.values, b.column, b.tangent});
  return c;
}

std::vector<double> NormalEquations::Values() const {
  std::vector<double> v;
  for (const Block& b : blocks_) v.insert(v.end(), b.values, b.values + b.ambient);
  return v;
}

void NormalEquations::SetValues(const std::vector<double>& values) const {
  size_t k = 0;
  for (const Block& b : blocks_) {
    std::copy(values.begin() + k, values.begin() + k + b.ambient, b.values);
    k += b.ambient;
  }
}

void NormalEquations::SetValuesPlus(const std::vector<double>& values,
                                    const std::vector<double>& delta) const {
  size_t k = 0;
  for (const Block& b : blocks_) {
    const double* x = values.data() + k;
    k += b.ambient;
    if (b.manifold) {
      b.manifold->Plus(x, delta.data() + b.column, b.values);
    } else {
      for (int i = 0; i < b.ambient; ++i) b.values[i] = x[i] + delta[b.column + i];
    }
  }
}

}  // namespace smoother
}  // namespace navfuse
