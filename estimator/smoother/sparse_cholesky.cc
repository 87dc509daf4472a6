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

Split MakeSplit(const std::vector<int>& cs, const std::vector<int>& ri) {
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
  s.where.resize(ri.size());
  s.kind.resize(ri.size());
  s.sparse_start.assign(1, 0);
  for (int c = 0; c < n; ++c) {
    for (int k = cs[c]; k < cs[c + 1]; ++k) {
      const int pr = s.part[ri[k]], pc = s.part[c];
      if (pr >= 0 && pc >= 0) {
        s.kind[k] = 0;
        s.where[k] = static_cast<int>(s.sparse_index.size());
        s.sparse_index.push_back(pr);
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
    if (s.part[c] >= 0) s.sparse_start.push_back(static_cast<int>(s.sparse_index.size()));
  }
  return s;
}

}  // namespace

// The matrix [A B; B' C], A the sparse columns' block, C the border's: A = P' L L' P by CHOLMOD,
// W = L^-1 P B, and the border's Schur complement S = C - W'W by a dense Cholesky.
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
    cc.method[0].ordering = CHOLMOD_AMD;
    cc.supernodal = CHOLMOD_SIMPLICIAL;  // the sparse block's columns are short: no BLAS
    cc.final_ll = 1;                     // L L', for W = L^-1 P B
  }
  ~Impl() {
    Free();
    cholmod_finish(&cc);
  }
  void Free() {
    for (Work* w : {&border_work, &vector_work})
      for (cholmod_dense** d : {&w->t, &w->u, &w->y, &w->e})
        if (*d) cholmod_free_dense(d, &cc);
    if (l) cholmod_free_factor(&l, &cc);
    if (a) cholmod_free_sparse(&a, &cc);
  }
  bool Analyse(const std::vector<int>& cs, const std::vector<int>& ri) {
    Free();
    column_start.clear();
    split = MakeSplit(cs, ri);
    const size_t n = split.sparse;
    a = cholmod_allocate_sparse(n, n, split.sparse_index.size(), /*sorted=*/1, /*packed=*/1,
                                /*stype=*/1, CHOLMOD_REAL, &cc);
    if (!a) return false;
    std::copy(split.sparse_start.begin(), split.sparse_start.end(), static_cast<int*>(a->p));
    std::copy(split.sparse_index.begin(), split.sparse_index.end(), static_cast<int*>(a->i));
    l = cholmod_analyze(a, &cc);
    if (!l || cc.status != CHOLMOD_OK) return false;
    column_start = cs;
    row_index = ri;
    return true;
  }
  // CHOLMOD's solve results and workspaces, one set for the border's columns and one for a
  // vector (cholmod_solve2 reallocates them where the column count changes).
  struct Work {
    cholmod_dense *t = nullptr, *u = nullptr, *y = nullptr, *e = nullptr;
  } border_work, vector_work;
  // x = L^-1 P x (CHOLMOD_P then CHOLMOD_L) or P' L'^-1 x (CHOLMOD_Lt then CHOLMOD_Pt), in
  // place, for k columns.
  bool Apply(int first, int second, double* x, int k) {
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
    if (!cholmod_solve2(first, l, &in, nullptr, &w.t, nullptr, &w.y, &w.e, &cc)) return false;
    if (!cholmod_solve2(second, l, w.t, nullptr, &w.u, nullptr, &w.y, &w.e, &cc)) return false;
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
  if (!m.Apply(CHOLMOD_P, CHOLMOD_L, m.w.data(), s.border)) return false;
  Eigen::MatrixXd schur = m.c.selfadjointView<Eigen::Upper>();
  schur.noalias() -= m.w.transpose() * m.w;
  m.schur.compute(schur);
  return m.schur.info() == Eigen::Success;
}

bool SparseCholesky::Solve(const std::vector<double>& b, std::vector<double>* x) {
  Impl& m = *impl_;
  if (!m.l) return false;
  const Split& s = m.split;
  // [A B; B' C] [xs; xg] = [bs; bg]: with z = L^-1 P bs, S xg = bg - W'z, L' P xs = z - W xg.
  Eigen::VectorXd z(s.sparse), bg(s.border);
  for (size_t c = 0; c < b.size(); ++c) {
    if (s.part[c] >= 0)
      z[s.part[c]] = b[c];
    else
      bg[-s.part[c] - 1] = b[c];
  }
  if (!m.Apply(CHOLMOD_P, CHOLMOD_L, z.data(), 1)) return false;
  Eigen::VectorXd xg;
  if (s.border > 0) {
    xg = m.schur.solve(bg - m.w.transpose() * z);
    z.noalias() -= m.w * xg;
  }
  if (!m.Apply(CHOLMOD_Lt, CHOLMOD_Pt, z.data(), 1)) return false;
  x->resize(b.size());
  for (size_t c = 0; c < b.size(); ++c)
    (*x)[c] = s.part[c] >= 0 ? z[s.part[c]] : xg[-s.part[c] - 1];
  return true;
}

}  // namespace smoother
}  // namespace navfuse
