#include "estimator/smoother/sparse_cholesky.h"

#include <suitesparse/cholmod.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>

namespace navfuse {
namespace smoother {
namespace {

// A column is in the dense border where its pattern reaches more than this many columns, or
// a sixteenth of them: the drive's global parameters, which every knot's factors share.
constexpr int kMinBorderDegree = 64;
constexpr int kBorderFraction = 16;

// The pattern's split: the sparse columns (factored by CHOLMOD) and the dense border.
struct Split {
  std::vector<int> part;   // per column: index among the sparse columns, or -(border index) - 1
  std::vector<int> where;  // per entry: index into the sparse matrix, B or C (by kind)
  std::vector<char> kind;  // 0 sparse, 1 B (sparse row x border column), 2 C (border x border)
  std::vector<int> sparse_start, sparse_index;
  int sparse = 0, border = 0;
};

// The split, the sparse columns numbered by `order` (sparse column i, counted as the columns
// come, becomes order[i]; empty: as they come), and the sparse block's upper triangle in that
// numbering, rows sorted in each column.
Split MakeSplit(const std::vector<int>& cs, const std::vector<int>& ri,
                const std::vector<int>& order) {
  const int n = static_cast<int>(cs.size()) - 1;
  std::vector<int> degree(n, 0);
  for (int c = 0; c < n; ++c) {
    degree[c] += cs[c + 1] - cs[c];
    for (int k = cs[c]; k < cs[c + 1]; ++k)
      if (ri[k] != c) ++degree[ri[k]];
  }
  Split s;
  s.part.resize(n);
  const int limit = std::max(kMinBorderDegree, n / kBorderFraction);
  for (int c = 0; c < n; ++c) s.part[c] = degree[c] > limit ? -(s.border++) - 1 : s.sparse++;
  if (!order.empty())
    for (int& q : s.part)
      if (q >= 0) q = order[q];
  s.where.resize(ri.size());
  s.kind.resize(ri.size());
  s.sparse_start.assign(s.sparse + 1, 0);
  for (int c = 0; c < n; ++c) {
    for (int k = cs[c]; k < cs[c + 1]; ++k) {
      const int pr = s.part[ri[k]], pc = s.part[c];
      if (pr >= 0 && pc >= 0) {
        s.kind[k] = 0;
        ++s.sparse_start[std::max(pr, pc) + 1];
      } else if (pr < 0 && pc < 0) {
        // Upper triangle of C, column-major g x g: (row, column) of the border.
        s.kind[k] = 2;
        s.where[k] = (-pr - 1) + (-pc - 1) * s.border;
      } else {
        // B is sparse rows x border columns, column-major.
        const int row = pr >= 0 ? pr : pc, col = pr >= 0 ? -pc - 1 : -pr - 1;
        s.kind[k] = 1;
        s.where[k] = row + col * s.sparse;
      }
    }
  }
  for (int c = 0; c < s.sparse; ++c) s.sparse_start[c + 1] += s.sparse_start[c];
  // Each entry of the sparse block at its column's next place, then the columns sorted by row.
  std::vector<int> next(s.sparse_start.begin(), s.sparse_start.end() - 1);
  std::vector<int> entry(s.sparse_start.back());
  s.sparse_index.resize(entry.size());
  for (int c = 0; c < n; ++c)
    for (int k = cs[c]; k < cs[c + 1]; ++k) {
      if (s.kind[k] != 0) continue;
      const int pr = s.part[ri[k]], pc = s.part[c];
      const int at = next[std::max(pr, pc)]++;
      s.sparse_index[at] = std::min(pr, pc);
      entry[at] = k;
    }
  std::vector<std::pair<int, int>> column;
  for (int c = 0; c < s.sparse; ++c) {
    const int b = s.sparse_start[c], e = s.sparse_start[c + 1];
    column.clear();
    for (int a = b; a < e; ++a) column.emplace_back(s.sparse_index[a], entry[a]);
    std::sort(column.begin(), column.end());
    for (int a = b; a < e; ++a) {
      s.sparse_index[a] = column[a - b].first;
      s.where[column[a - b].second] = a;
    }
  }
  return s;
}

}  // namespace

// The matrix [A B; B' C], A the sparse columns' block (in its fill-reducing order), C the
// border's: A = L L' by CHOLMOD, W = L^-1 B, and the border's Schur complement S = C - W'W by a
// dense Cholesky.
struct SparseCholesky::Impl {
  cholmod_common cc;
  cholmod_sparse* a = nullptr;
  cholmod_factor* l = nullptr;
  std::vector<int> column_start, row_index;  // the analysed pattern
  Split split;
  Eigen::MatrixXd b, w, c;
  Eigen::LLT<Eigen::MatrixXd> schur;

  Impl() {
    cholmod_start(&cc);
    cc.print = 0;
    cc.nmethods = 1;
    cc.supernodal = CHOLMOD_SIMPLICIAL;  // the sparse block's columns are short: no BLAS
    cc.final_ll = 1;                     // L L', for W = L^-1 B
  }
  ~Impl() {
    Free();
    cholmod_finish(&cc);
  }
  void Free() {
    for (Work* w : {&border_work, &vector_work})
      for (cholmod_dense** d : {&w->u, &w->y, &w->e})
        if (*d) cholmod_free_dense(d, &cc);
    if (l) cholmod_free_factor(&l, &cc);
    if (a) cholmod_free_sparse(&a, &cc);
  }
  // The sparse block in the AMD order, numbered in that order, so that CHOLMOD factors it as it
  // stands: given a permutation of its own, it permutes and transposes the matrix twice in every
  // factorisation.
  bool Analyse(const std::vector<int>& cs, const std::vector<int>& ri) {
    Free();
    column_start.clear();
    split = MakeSplit(cs, ri, {});
    cc.method[0].ordering = CHOLMOD_AMD;
    cc.postorder = 1;
    if (!AnalyseBlock()) return false;
    std::vector<int> order(split.sparse);
    const int* perm = static_cast<const int*>(l->Perm);
    for (int k = 0; k < split.sparse; ++k) order[perm[k]] = k;
    Free();
    split = MakeSplit(cs, ri, order);
    cc.method[0].ordering = CHOLMOD_NATURAL;
    cc.postorder = 0;  // postordering would permute again
    if (!AnalyseBlock() || l->ordering != CHOLMOD_NATURAL) return false;
    column_start = cs;
    row_index = ri;
    return true;
  }
  bool AnalyseBlock() {
    const size_t n = split.sparse;
    a = cholmod_allocate_sparse(n, n, split.sparse_index.size(), /*sorted=*/1, /*packed=*/1,
                                /*stype=*/1, CHOLMOD_REAL, &cc);
    if (!a) return false;
    std::copy(split.sparse_start.begin(), split.sparse_start.end(), static_cast<int*>(a->p));
    std::copy(split.sparse_index.begin(), split.sparse_index.end(), static_cast<int*>(a->i));
    l = cholmod_analyze(a, &cc);
    return l && cc.status == CHOLMOD_OK;
  }
  // CHOLMOD's solve results and workspaces, one set for the border's columns and one for a
  // vector (cholmod_solve2 reallocates them where the column count changes).
  struct Work {
    cholmod_dense *u = nullptr, *y = nullptr, *e = nullptr;
  } border_work, vector_work;
  // x = L^-1 x (CHOLMOD_L) or L'^-1 x (CHOLMOD_Lt), in place, for k columns.
  bool Apply(int system, double* x, int k) {
    Work& w = k == 1 ? vector_work : border_work;
    cholmod_dense in;
    in.nrow = split.sparse;
    in.ncol = k;
    in.nzmax = in.nrow * k;
    in.d = in.nrow;
    in.x = x;
    in.z = nullptr;
    in.xtype = CHOLMOD_REAL;
    in.dtype = CHOLMOD_DOUBLE;
    if (!cholmod_solve2(system, l, &in, nullptr, &w.u, nullptr, &w.y, &w.e, &cc)) return false;
    std::copy_n(static_cast<const double*>(w.u->x), in.nzmax, x);
    return true;
  }
};

SparseCholesky::SparseCholesky() : impl_(new Impl) {}
SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::Factor(const std::vector<int>& column_start, const std::vector<int>& row_index,
                            const std::vector<double>& values) {
  Impl& m = *impl_;
  if (column_start.size() < 2) return false;
  if (!m.l || column_start != m.column_start || row_index != m.row_index) {
    ++analyses_;
    if (!m.Analyse(column_start, row_index)) return false;
  }
  const Split& s = m.split;
  double* ax = static_cast<double*>(m.a->x);
  m.b.setZero(s.sparse, s.border);
  m.c.setZero(s.border, s.border);
  for (size_t k = 0; k < values.size(); ++k) {
    if (s.kind[k] == 0) ax[s.where[k]] = values[k];
    if (s.kind[k] == 1) m.b.data()[s.where[k]] = values[k];
    if (s.kind[k] == 2) m.c.data()[s.where[k]] = values[k];
  }
  if (!cholmod_factorize(m.a, m.l, &m.cc) || m.cc.status != CHOLMOD_OK || m.l->minor != m.l->n)
    return false;
  if (s.border == 0) return true;
  m.w = m.b;
  if (!m.Apply(CHOLMOD_L, m.w.data(), s.border)) return false;
  Eigen::MatrixXd schur = m.c.selfadjointView<Eigen::Upper>();
  schur.noalias() -= m.w.transpose() * m.w;
  m.schur.compute(schur);
  return m.schur.info() == Eigen::Success;
}

void SparseCholesky::Release() {
  Impl& m = *impl_;
  m.Free();
  m.column_start.clear();
  m.row_index.clear();
  m.split = Split{};
  m.b = m.w = m.c = Eigen::MatrixXd();
}

std::vector<int> SparseCholesky::Order(const std::vector<int>& column_start,
                                       const std::vector<int>& row_index) const {
  const Impl& m = *impl_;
  if (!m.l || column_start != m.column_start || row_index != m.row_index) return {};
  std::vector<int> order(m.split.part);
  for (int& q : order)
    if (q < 0) q = m.split.sparse - q - 1;
  return order;
}

bool SparseCholesky::Solve(const std::vector<double>& b, std::vector<double>* x) {
  Impl& m = *impl_;
  if (!m.l) return false;
  const Split& s = m.split;
  // [A B; B' C] [xs; xg] = [bs; bg]: with z = L^-1 bs, S xg = bg - W'z, L' xs = z - W xg.
  Eigen::VectorXd z(s.sparse), bg(s.border);
  for (size_t c = 0; c < b.size(); ++c) {
    if (s.part[c] >= 0)
      z[s.part[c]] = b[c];
    else
      bg[-s.part[c] - 1] = b[c];
  }
  if (!m.Apply(CHOLMOD_L, z.data(), 1)) return false;
  Eigen::VectorXd xg;
  if (s.border > 0) {
    xg = m.schur.solve(bg - m.w.transpose() * z);
    z.noalias() -= m.w * xg;
  }
  if (!m.Apply(CHOLMOD_Lt, z.data(), 1)) return false;
  x->resize(b.size());
  for (size_t c = 0; c < b.size(); ++c)
    (*x)[c] = s.part[c] >= 0 ? z[s.part[c]] : xg[-s.part[c] - 1];
  return true;
}

}  // namespace smoother
}  // namespace navfuse
