// Palabos peer of `softsand bench lbm`: a fully periodic N^3 D3Q19 box in double precision,
// BGK or TRT (Palabos 1.5's TRTdynamics, fixed odd-moment rate s- = 1.1), timed with
// Palabos' own collideAndStream().
//
// Usage: palabos_peer [N=128] [WARM=10] [ITERS=50] [bgk|trt] [TAU=0.6] [REPS=1]
// Prints (rank 0 only):  mlups=<value>   (million lattice-cell updates per second, wall clock;
// with REPS > 1, ITERS iterations are timed REPS times back to back and the fastest counts)
//
// Initial state: equilibrium at rho = 1 with a small Taylor-Green-like velocity field
// (amplitude 0.01 in lattice units), so the collision does real work from the first step.
//
// Build (see build_and_run.sh): mpicxx -O3 -DNDEBUG -DPLB_MPI_PARALLEL $(pkg-config --cflags eigen3)
//   -I/usr/include/palabos palabos_peer.cpp -lplb -ltinyxml
// The umbrella header palabos3D.hh does not compile with g++ 12 (multiGrid headers), so only
// the parts this program needs are included, each with its template definitions (.hh).

#include "core/globalDefs.h"
#include "parallelism/headers3D.h"
#include "latticeBoltzmann/headers3D.h"
#include "core/headers3D.h"
#include "basicDynamics/headers3D.h"
#include "complexDynamics/trtDynamics.h"
#include "atomicBlock/headers3D.h"
#include "multiBlock/headers3D.h"
#include "dataProcessors/headers3D.h"
#include "io/headers3D.h"
#include "coProcessors/headers3D.h"

#include "parallelism/headers3D.hh"
#include "latticeBoltzmann/headers3D.hh"
#include "core/headers3D.hh"
#include "basicDynamics/headers3D.hh"
#include "complexDynamics/trtDynamics.hh"
#include "atomicBlock/headers3D.hh"
#include "multiBlock/headers3D.hh"
#include "dataProcessors/headers3D.hh"
#include "io/headers3D.hh"
#include "coProcessors/headers3D.hh"  // referenced by the multi-block code

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

using namespace plb;

typedef double T;
#define DESCRIPTOR descriptors::D3Q19Descriptor

namespace {

// rho = 1 and a divergence-free periodic velocity field of amplitude u0.
class TaylorGreenInit {
public:
    TaylorGreenInit(plint n, T u0) : n_(n), u0_(u0) {}
    void operator()(plint iX, plint iY, plint iZ, T& rho, Array<T, 3>& u) const {
        const T k = 2.0 * std::acos(-1.0) / (T)n_;
        rho = 1.0;
        u[0] = u0_ * std::sin(k * iX) * std::cos(k * iY) * std::cos(k * iZ);
        u[1] = -u0_ * std::cos(k * iX) * std::sin(k * iY) * std::cos(k * iZ);
        u[2] = 0.0;
    }

private:
    plint n_;
    T u0_;
};

long argOr(int argc, char** argv, int i, long dflt) {
    return argc > i ? std::atol(argv[i]) : dflt;
}

}  // namespace

int main(int argc, char* argv[]) {
    plbInit(&argc, &argv);

    const plint n = argOr(argc, argv, 1, 128);
    const plint warm = argOr(argc, argv, 2, 10);
    const plint iters = argOr(argc, argv, 3, 50);
    const std::string op = argc > 4 ? argv[4] : "bgk";
    const T tau = argc > 5 ? std::atof(argv[5]) : 0.6;
    const plint reps = argOr(argc, argv, 6, 1);
    const T omega = 1.0 / tau;
    if (n < 4 || warm < 0 || iters < 1 || reps < 1 || (op != "bgk" && op != "trt") || !(tau > 0.5)) {
        pcout << "usage: palabos_peer [N>=4] [WARM>=0] [ITERS>=1] [bgk|trt] [TAU>0.5] [REPS>=1]"
              << std::endl;
        return 2;
    }

    Dynamics<T, DESCRIPTOR>* dyn = (op == "trt")
        ? static_cast<Dynamics<T, DESCRIPTOR>*>(new TRTdynamics<T, DESCRIPTOR>(omega))
        : static_cast<Dynamics<T, DESCRIPTOR>*>(new BGKdynamics<T, DESCRIPTOR>(omega));
    MultiBlockLattice3D<T, DESCRIPTOR> lattice(n, n, n, dyn);
    lattice.periodicity().toggleAll(true);
    // statistics (average energy, rho) off: the benchmark times collide-and-stream only
    lattice.toggleInternalStatistics(false);

    initializeAtEquilibrium(lattice, lattice.getBoundingBox(), TaylorGreenInit(n, 0.01));
    lattice.initialize();

    for (plint i = 0; i < warm; ++i) lattice.collideAndStream();

    double secs = 0.0;
    for (plint r = 0; r < reps; ++r) {
#ifdef PLB_MPI_PARALLEL
        MPI_Barrier(MPI_COMM_WORLD);
#endif
        const auto t0 = std::chrono::steady_clock::now();
        for (plint i = 0; i < iters; ++i) lattice.collideAndStream();
#ifdef PLB_MPI_PARALLEL
        MPI_Barrier(MPI_COMM_WORLD);
#endif
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
#ifdef PLB_MPI_PARALLEL
        // every rank must agree on the time (rank 0 prints it)
        MPI_Bcast(&s, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
#endif
        if (r == 0 || s < secs) secs = s;
    }

    // sanity: the mean density must stay 1 (periodic box, mass conserved)
    const T rhoMean = computeAverageDensity(lattice);
    const double cells = (double)n * (double)n * (double)n;
    pcout << "palabos_peer: N=" << n << " op=" << op << " tau=" << tau
          << " ranks=" << global::mpi().getSize() << " warm=" << warm << " iters=" << iters
          << " reps=" << reps << " best_seconds=" << secs << " mean_rho=" << rhoMean << std::endl;
    if (!(std::fabs(rhoMean - 1.0) < 1e-6)) {
        pcout << "palabos_peer: mean density drifted, result rejected" << std::endl;
        return 1;
    }
    pcout << "mlups=" << cells * (double)iters / secs / 1e6 << std::endl;
    return 0;
}
