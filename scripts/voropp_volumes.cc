// Per-cell volumes and face counts from voro++ (an independent engine), for cross-checks:
//   voropp_volumes SEEDS.txt X0 Y0 Z0 X1 Y1 Z1 PERIODIC(0|1)
// SEEDS.txt: lines "id x y z". Output: lines "id volume faces", in input order.
#include "voro++.hh"
#include <cstdio>
#include <cstdlib>
#include <vector>
using namespace voro;

int main(int argc, char **argv) {
    if (argc != 9) {
        std::fprintf(stderr, "usage: %s SEEDS x0 y0 z0 x1 y1 z1 periodic\n", argv[0]);
        return 2;
    }
    FILE *f = std::fopen(argv[1], "r");
    if (!f) { std::perror(argv[1]); return 2; }
    double b[6];
    for (int k = 0; k < 6; k++) b[k] = std::atof(argv[2 + k]);
    const bool per = std::atoi(argv[8]) != 0;
    std::vector<int> ids;
    std::vector<double> xyz;
    int id;
    double x, y, z;
    while (std::fscanf(f, "%d %lf %lf %lf", &id, &x, &y, &z) == 4) {
        ids.push_back(id);
        xyz.push_back(x); xyz.push_back(y); xyz.push_back(z);
    }
    std::fclose(f);
    container con(b[0], b[3], b[1], b[4], b[2], b[5], 2, 2, 2, per, per, per, 8);
    for (size_t i = 0; i < ids.size(); i++) con.put(ids[i], xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    std::vector<double> vol(ids.size(), -1.0);
    std::vector<int> nf(ids.size(), 0);
    voronoicell_neighbor c;
    c_loop_all cl(con);
    if (cl.start()) do {
        if (con.compute_cell(c, cl)) {
            int p = cl.pid();
            vol[p] = c.volume();
            nf[p] = c.number_of_faces();
        }
    } while (cl.inc());
    for (size_t i = 0; i < ids.size(); i++) std::printf("%d %.17g %d\n", ids[i], vol[ids[i]], nf[ids[i]]);
    return 0;
}
