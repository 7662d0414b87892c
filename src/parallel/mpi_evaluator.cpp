#include "simplan/mpi_evaluator.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>

#ifdef SIMPLAN_WITH_MPI
// The C API only: the C++ bindings (deprecated, removed in MPI-3) would need libmpi_cxx.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include "simplan/error.hpp"

namespace simplan {

bool MpiEvaluator::compiledIn() {
#ifdef SIMPLAN_WITH_MPI
  return true;
#else
  return false;
#endif
}

#ifdef SIMPLAN_WITH_MPI

namespace {

// Open MPI, MPICH / Intel MPI (Hydra), PMIx and Slurm's PMI set these in every process they start.
// Without one of them MPI_Init would make a singleton: harmless, but it costs time and may print
// network warnings for every simplan command run by hand.
bool launchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char msg[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, msg, &len);
    std::fprintf(stderr, "error: MPI: %s failed: %.*s\n", what, len, msg);
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
}

// MPI_Wait would spin a core at 100% (Open MPI busy-polls); a waiting rank has nothing to do, and on
// a shared machine its core is better left to the rank that works.
void politeWait(MPI_Request& req, const char* what) {
  int done = 0;
  for (int polls = 0;; ++polls) {
    check(MPI_Test(&req, &done, MPI_STATUS_IGNORE), what);
    if (done) return;
    // The first polls are quick: the gather after a generation usually completes at once.
    std::this_thread::sleep_for(std::chrono::microseconds(polls < 100 ? 20 : 1000));
  }
}

// The header every generation starts with: gene count (-1: stop) and dimension.
constexpr long long kStop = -1;

long long shareOf(long long count, int rank, int size) { return count > rank ? (count - rank + size - 1) / size : 0; }

}  // namespace

MpiEvaluator::MpiEvaluator() {
  int already = 0;
  MPI_Initialized(&already);
  if (!already) {
    if (!launchedByMpi()) return;
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    initialized_here_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiEvaluator::~MpiEvaluator() {
  release();
  if (initialized_here_) MPI_Finalize();
}

void MpiEvaluator::release() {
  if (size_ <= 1 || rank_ != 0 || released_) return;
  released_ = true;
  long long header[2] = {kStop, 0};
  MPI_Request req;
  check(MPI_Ibcast(header, 2, MPI_LONG_LONG, 0, MPI_COMM_WORLD, &req), "MPI_Ibcast");
  politeWait(req, "MPI_Ibcast");
}

void MpiEvaluator::abort(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (size_ > 1 || initialized_here_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

namespace {

// One generation on any rank: the genes (already broadcast into `flat`), this rank's share
// evaluated, everything gathered on rank 0 into `out`. Returns this rank's exception, if any.
std::exception_ptr evaluateShare(long long count, int dim, std::vector<double>& flat, int rank, int size,
                                 const BatchFunction& local, std::vector<Evaluation>* out) {
  check(MPI_Bcast(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
  const long long mine = shareOf(count, rank, size);
  std::vector<VecX> x;
  x.reserve(static_cast<size_t>(mine));
  for (long long i = rank; i < count; i += size) x.push_back(Eigen::Map<const VecX>(flat.data() + i * dim, dim));
  std::vector<Evaluation> e;
  std::exception_ptr error;
  try {
    local(x, e);
    if (static_cast<long long>(e.size()) != mine) throw Error("", 0, "", "the local batch returned too few results");
  } catch (...) {
    error = std::current_exception();
    e.assign(static_cast<size_t>(mine), Evaluation{});
  }
  // Per point: f, feasible, and its diverged rollouts by reason.
  constexpr int kFields = 4;
  std::vector<double> send(kFields * static_cast<size_t>(mine));
  for (size_t i = 0; i < e.size(); ++i) {
    send[kFields * i] = e[i].f;
    send[kFields * i + 1] = e[i].feasible ? 1.0 : 0.0;
    send[kFields * i + 2] = e[i].diverged[0];
    send[kFields * i + 3] = e[i].diverged[1];
  }
  std::vector<int> counts, displs;
  std::vector<double> recv;
  if (rank == 0) {
    counts.resize(size);
    displs.resize(size);
    int at = 0;
    for (int r = 0; r < size; ++r) {
      counts[r] = static_cast<int>(kFields * shareOf(count, r, size));
      displs[r] = at;
      at += counts[r];
    }
    recv.resize(static_cast<size_t>(at));
  }
  MPI_Request req;
  check(MPI_Igatherv(send.data(), static_cast<int>(send.size()), MPI_DOUBLE, recv.data(), counts.data(), displs.data(),
                     MPI_DOUBLE, 0, MPI_COMM_WORLD, &req),
        "MPI_Igatherv");
  politeWait(req, "MPI_Igatherv");
  if (rank == 0) {
    out->assign(static_cast<size_t>(count), Evaluation{});
    // Rank r's block holds genes r, r + size, ... in that order.
    for (int r = 0; r < size; ++r)
      for (long long k = 0; k < shareOf(count, r, size); ++k) {
        const double* v = recv.data() + displs[r] + kFields * k;
        Evaluation& ev = (*out)[static_cast<size_t>(r + k * size)];
        ev.f = v[0];
        ev.feasible = v[1] != 0.0;
        ev.diverged = {static_cast<int>(v[2]), static_cast<int>(v[3])};
      }
  }
  return error;
}

}  // namespace

void MpiEvaluator::evaluate(const std::vector<VecX>& x, std::vector<Evaluation>& out, const BatchFunction& local) {
  if (size_ <= 1) {
    local(x, out);
    return;
  }
  if (rank_ != 0) throw Error("", 0, "", "MpiEvaluator::evaluate is for rank 0; the other ranks serve()");
  if (released_) throw Error("", 0, "", "MpiEvaluator::evaluate after release()");
  const int dim = x.empty() ? 0 : static_cast<int>(x[0].size());
  for (const VecX& g : x)
    if (g.size() != dim) throw Error("", 0, "", "MpiEvaluator::evaluate: genes of different sizes");
  long long header[2] = {static_cast<long long>(x.size()), dim};
  MPI_Request req;
  check(MPI_Ibcast(header, 2, MPI_LONG_LONG, 0, MPI_COMM_WORLD, &req), "MPI_Ibcast");
  politeWait(req, "MPI_Ibcast");
  std::vector<double> flat(x.size() * static_cast<size_t>(dim));
  for (size_t i = 0; i < x.size(); ++i) Eigen::Map<VecX>(flat.data() + i * dim, dim) = x[i];
  const std::exception_ptr error = evaluateShare(header[0], dim, flat, rank_, size_, local, &out);
  if (error) std::rethrow_exception(error);
}

void MpiEvaluator::serve(const BatchFunction& local) {
  if (size_ <= 1 || rank_ == 0) return;
  for (;;) {
    long long header[2] = {0, 0};
    MPI_Request req;
    check(MPI_Ibcast(header, 2, MPI_LONG_LONG, 0, MPI_COMM_WORLD, &req), "MPI_Ibcast");
    politeWait(req, "MPI_Ibcast");
    if (header[0] == kStop) return;
    std::vector<double> flat(static_cast<size_t>(header[0] * header[1]));
    const std::exception_ptr error =
        evaluateShare(header[0], static_cast<int>(header[1]), flat, rank_, size_, local, nullptr);
    if (error) {
      try {
        std::rethrow_exception(error);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "error: rank %d: %s\n", rank_, e.what());
      } catch (...) {
        std::fprintf(stderr, "error: rank %d: unknown exception\n", rank_);
      }
      abort(2);
    }
  }
}

#else  // one process

MpiEvaluator::MpiEvaluator() = default;
MpiEvaluator::~MpiEvaluator() = default;
void MpiEvaluator::release() {}
void MpiEvaluator::abort(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::exit(code);
}
void MpiEvaluator::evaluate(const std::vector<VecX>& x, std::vector<Evaluation>& out, const BatchFunction& local) {
  local(x, out);
}
void MpiEvaluator::serve(const BatchFunction&) {}

#endif

}  // namespace simplan
