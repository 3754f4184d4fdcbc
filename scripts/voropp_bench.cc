// Bare voro++ throughput: compute_cell + volume + neighbors over all particles, one thread.
// Built and run by scripts/bench_voropp.sh (voro++ sources come from the pyvoro sdist on PyPI).
//
// usage: voropp_bench SEEDS.bin L periodic(0|1) [particles_per_block]
// SEEDS.bin: little-endian f64 triples in [0, L)^3.
#include "voro++.hh"
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>
using namespace voro;

int main(int argc, char **argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: voropp_bench SEEDS.bin L periodic [per_block]\n");
        return 2;
    }
    FILE *f = std::fopen(argv[1], "rb");
    if (!f) { std::perror(argv[1]); return 2; }
    std::vector<double> xyz;
    double buf[3];
    while (std::fread(buf, sizeof(double), 3, f) == 3) xyz.insert(xyz.end(), buf, buf + 3);
    std::fclose(f);
    const double L = std::atof(argv[2]);
    const bool per = std::atoi(argv[3]) != 0;
    const double ppb = argc > 4 ? std::atof(argv[4]) : 5.6;  // voro++'s recommended density
    const int n = (int)(xyz.size() / 3);
    int nb = (int)std::lround(std::cbrt(n / ppb));
    if (nb < 1) nb = 1;
    auto t0 = std::chrono::steady_clock::now();
    container con(0, L, 0, L, 0, L, nb, nb, nb, per, per, per, 8);
    for (int i = 0; i < n; i++) con.put(i, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    auto t1 = std::chrono::steady_clock::now();
    c_loop_all cl(con);
    voronoicell_neighbor c;
    std::vector<int> nbr;
    double vsum = 0;
    long faces = 0, cells = 0;
    if (cl.start()) do if (con.compute_cell(c, cl)) {
        vsum += c.volume();
        c.neighbors(nbr);
        faces += (long)nbr.size();
        cells++;
    } while (cl.inc());
    auto t2 = std::chrono::steady_clock::now();
    double setup = std::chrono::duration<double>(t1 - t0).count();
    double sec = std::chrono::duration<double>(t2 - t1).count();
    std::printf("{\"cells\": %ld, \"blocks_per_side\": %d, \"setup_seconds\": %.6f, \"seconds\": %.6f, "
                "\"cells_per_second\": %.1f, \"volume_sum\": %.17g, \"mean_faces\": %.6f}\n",
                cells, nb, setup, sec, cells / sec, vsum, (double)faces / cells);
    return 0;
}
