// LAPACK's nonsymmetric eigensolver (dgeev) from Debian's OpenBLAS, for the decompositions of large models
// (SpectralPropagator, Method::structured). Loaded at first use with dlopen, so that a process that never
// decomposes a large model neither maps the library nor pays its start-up; the path is the one CMake found
// (CLUNK_OPENBLAS_PATH, the pthread build: its calls may run concurrently). OpenBLAS's own threads are set
// to one at load and again before any call that finds them changed: its results depend on its thread
// count, and clunk's parallelism is across scenes.
#pragma once

#include <Eigen/Dense>

namespace clunk::lapack {

/// Whether dgeev could be loaded (the library at CLUNK_OPENBLAS_PATH, with dgeev_,
/// openblas_set_num_threads and openblas_get_num_threads). Thread-safe; decided once per process.
bool available();

/// Eigenvalues and right eigenvectors of the real square matrix A by dgeev (balancing, Hessenberg
/// reduction, multishift QR with aggressive early deflation; doc/design.md). Conjugate pairs are adjacent,
/// positive imaginary part first, with exactly negated imaginary parts and conjugate vectors, like
/// Eigen::EigenSolver; each vector has unit 2-norm. Returns false if dgeev did not converge or the
/// library is not available.
bool eigen_decomposition(const Eigen::MatrixXd& A, Eigen::VectorXcd& lambda, Eigen::MatrixXcd& V);

}  // namespace clunk::lapack
