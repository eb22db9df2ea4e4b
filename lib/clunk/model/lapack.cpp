#include "clunk/model/lapack.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <complex>
#include <vector>

namespace clunk::lapack {
namespace {

using Dgeev = void (*)(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* wr,
                       double* wi, double* vl, const int* ldvl, double* vr, const int* ldvr, double* work,
                       const int* lwork, int* info);
using SetThreads = void (*)(int);
using GetThreads = int (*)();

struct OpenBlas {
  Dgeev dgeev = nullptr;
  SetThreads set_threads = nullptr;
  GetThreads get_threads = nullptr;
};

// Immutable once loaded (a function-local static: initialised once, thread-safe). The handle is never
// closed: OpenBLAS's threads live until the process ends.
OpenBlas load() {
#ifdef CLUNK_OPENBLAS_PATH
  void* handle = dlopen(CLUNK_OPENBLAS_PATH, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) return {};
  OpenBlas lib{reinterpret_cast<Dgeev>(dlsym(handle, "dgeev_")),
               reinterpret_cast<SetThreads>(dlsym(handle, "openblas_set_num_threads")),
               reinterpret_cast<GetThreads>(dlsym(handle, "openblas_get_num_threads"))};
  if (lib.dgeev == nullptr || lib.set_threads == nullptr || lib.get_threads == nullptr) return {};
  lib.set_threads(1);
  return lib;
#else
  return {};
#endif
}

const OpenBlas& openblas() {
  static const OpenBlas lib = load();
  return lib;
}

}  // namespace

bool available() { return openblas().dgeev != nullptr; }

bool eigen_decomposition(const Eigen::MatrixXd& A, Eigen::VectorXcd& lambda, Eigen::MatrixXcd& V) {
  const OpenBlas& lib = openblas();
  const Dgeev dgeev = lib.dgeev;
  if (dgeev == nullptr || A.rows() != A.cols()) return false;
  // One thread for every call, not only the first: the count is the process's (numpy shares it when it
  // uses the same OpenBLAS), and a program may have raised it since. clunk only ever sets one, so its own
  // concurrent decompositions cannot undo each other's setting.
  if (lib.get_threads() != 1) lib.set_threads(1);
  const int n = static_cast<int>(A.rows());
  const int ld = std::max(1, n);
  Eigen::MatrixXd a = A;  // overwritten by dgeev
  std::vector<double> wr(static_cast<std::size_t>(n)), wi(static_cast<std::size_t>(n));
  Eigen::MatrixXd vr(n, n);
  double query = 0.0;
  int lwork = -1, info = 0;
  dgeev("N", "V", &n, a.data(), &ld, wr.data(), wi.data(), nullptr, &ld, vr.data(), &ld, &query, &lwork, &info);
  if (info != 0) return false;
  lwork = std::max(1, static_cast<int>(query));
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dgeev("N", "V", &n, a.data(), &ld, wr.data(), wi.data(), nullptr, &ld, vr.data(), &ld, work.data(), &lwork, &info);
  if (info != 0) return false;
  lambda.resize(n);
  V.resize(n, n);
  for (int j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(j);
    if (wi[k] == 0.0) {
      lambda(j) = wr[k];
      V.col(j) = vr.col(j).cast<std::complex<double>>();
      continue;
    }
    // A pair: columns j and j+1 of vr are the real and imaginary parts of the first vector.
    if (j + 1 >= n || !(wi[k] > 0.0)) return false;
    lambda(j) = {wr[k], wi[k]};
    lambda(j + 1) = std::conj(lambda(j));
    V.col(j).real() = vr.col(j);
    V.col(j).imag() = vr.col(j + 1);
    V.col(j + 1) = V.col(j).conjugate();
    ++j;
  }
  return true;
}

}  // namespace clunk::lapack
